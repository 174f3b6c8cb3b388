probeless_test(eval_tests
  SOURCES truth_test.cpp
  DEPENDS probeless_eval)
