probeless_test(eval_tests
  SOURCES truth_test.cpp summary_test.cpp
  DEPENDS probeless_eval)
