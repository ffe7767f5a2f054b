lara_add_test_area(learn test_lqr.cpp test_grid.cpp test_dynamic_programming.cpp)
