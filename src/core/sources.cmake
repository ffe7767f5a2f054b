set(LARA_AREA_SOURCES rng.cpp space.cpp criterion.cpp atomic_file.cpp binary_io.cpp trajectory.cpp episode.cpp)
