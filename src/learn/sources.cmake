set(LARA_AREA_SOURCES lqr.cpp grid.cpp dynamic_programming.cpp one_step_search.cpp traces.cpp sarsa.cpp lookahead.cpp perception.cpp
                      agent_io.cpp registry.cpp reactive_agent.cpp)
