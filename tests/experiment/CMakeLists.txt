lara_add_test_area(experiment test_registry.cpp test_config.cpp test_runner.cpp test_learning.cpp)
