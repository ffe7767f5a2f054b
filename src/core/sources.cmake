set(LARA_AREA_SOURCES rng.cpp space.cpp criterion.cpp atomic_file.cpp trajectory.cpp episode.cpp)
