probeless_test(estimate_tests
  SOURCES estimator_test.cpp
  DEPENDS probeless_estimate)
