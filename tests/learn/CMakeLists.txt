lara_add_test_area(learn test_lqr.cpp)
