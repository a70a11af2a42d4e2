find_package(benchmark REQUIRED)
add_executable(hddcal_bench bench_calibrate.cpp bench_interference.cpp bench_tracking.cpp bench_segment.cpp bench_path.cpp bench_fusion.cpp bench_tracklog.cpp bench_thermal.cpp bench_job.cpp bench_intersect.cpp bench_records.cpp bench_separation.cpp bench_live_job.cpp)
target_link_libraries(hddcal_bench PRIVATE hddcal::hddcal benchmark::benchmark hddcal_warnings)
# The estimators behind calibrate() (src/estimation/estimators.hpp), timed as the tests call them.
target_include_directories(hddcal_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(hddcal_bench PRIVATE HDDCAL_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
