add_executable(hddcal_cli main.cpp format.cpp cmd_calibrate.cpp cmd_simulate.cpp cmd_montecarlo.cpp cmd_demo.cpp cmd_survey.cpp cmd_track.cpp cmd_export.cpp cmd_report.cpp cmd_segment.cpp cmd_path.cpp cmd_reference.cpp cmd_job.cpp cmd_intersect.cpp cmd_separation.cpp cmd_records.cpp cmd_models.cpp cmd_export_path.cpp cmd_steer.cpp site_option.cpp)
set_target_properties(hddcal_cli PROPERTIES OUTPUT_NAME hddcal)
# httplib.h's network headers, once in a unity batch, break Eigen's headers included after them
# under clang: the server's file is compiled on its own.
set_source_files_properties(cmd_steer.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(hddcal_cli PRIVATE hddcal::hddcal CLI11::CLI11 fmt::fmt Threads::Threads PkgConfig::HTTPLIB hddcal_warnings)
if(HDDCAL_PCH)
  target_precompile_headers(hddcal_cli PRIVATE <CLI/CLI.hpp> <Eigen/Core> <fmt/format.h> <string> <vector>)
endif()
