set(LARA_AREA_SOURCES lqr.cpp grid.cpp)
