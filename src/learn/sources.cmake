set(LARA_AREA_SOURCES lqr.cpp grid.cpp dynamic_programming.cpp)
