probeless_test(eval_tests
  SOURCES truth_test.cpp summary_test.cpp public_scenes_test.cpp exposure_metadata_test.cpp bench_report_test.cpp bench_plot_test.cpp bench_run_test.cpp
  DEPENDS probeless_eval probeless_synth)
