set(LARA_AREA_SOURCES scenarios.cpp)
