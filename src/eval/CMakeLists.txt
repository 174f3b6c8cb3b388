probeless_stage(eval
  SOURCES truth.cpp evaluate.cpp summary.cpp child_process.cpp bench_run.cpp bench_report.cpp bench_plot.cpp
  DEPENDS probeless_pipeline nlohmann_json::nlohmann_json ${OpenCV_LIBS})
