# Google benchmark programs (never timed unit tests). One executable per topic: bench_<topic>.
find_package(benchmark REQUIRED)

function(gausshand_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark gausshand_test_paths
                        gausshand_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
endfunction()
gausshand_add_benchmark(bench_tracker SOURCES bench_tracker.cc DEPS gausshand::tracker)
gausshand_add_benchmark(bench_solver_vs_ceres SOURCES bench_solver_vs_ceres.cc DEPS gausshand::tracker Ceres::ceres)
gausshand_add_benchmark(bench_synth SOURCES bench_synth.cc DEPS gausshand::synth)
gausshand_add_benchmark(bench_forest SOURCES bench_forest.cc DEPS gausshand::detection gausshand::synth gausshand::io)
gausshand_add_benchmark(bench_guided SOURCES bench_guided.cc DEPS gausshand::tracker gausshand::synth gausshand::io)

gausshand_add_benchmark(bench_io SOURCES bench_io.cc DEPS gausshand::io)
gausshand_add_benchmark(bench_soak SOURCES bench_soak.cc DEPS gausshand::tracker)
gausshand_add_benchmark(bench_gestures SOURCES bench_gestures.cc DEPS gausshand::gestures)
gausshand_add_benchmark(bench_hand_finding SOURCES bench_hand_finding.cc DEPS gausshand::synth gausshand::image)
gausshand_add_benchmark(bench_stages SOURCES bench_stages.cc DEPS gausshand::tracker gausshand::synth gausshand::gestures)
gausshand_add_benchmark(bench_scaling SOURCES bench_scaling.cc DEPS gausshand::tracker gausshand::synth)
gausshand_add_benchmark(bench_multiview SOURCES bench_multiview.cc DEPS gausshand::tracker gausshand::synth)
