lara_add_test_area(experiment test_scenarios.cpp test_config.cpp test_runner.cpp test_learning.cpp)
