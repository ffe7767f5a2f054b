set(LARA_AREA_SOURCES integrator.cpp double_integrator.cpp pendulum.cpp)
