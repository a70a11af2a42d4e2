# Resources compiled in: the ISCWSA MWD Rev5 error model (the base of a unit's tool model);
# for the HTML report Chart.js from Debian's libjs-chart.js (MIT; its licence banner stays in
# the file) and the report's own script.
find_file(HDDCAL_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH REQUIRED
          DOC "Chart.js UMD bundle (Debian: libjs-chart.js)")
set(embedded)
foreach(pair "chartjs=${HDDCAL_CHARTJS}" "report_js=${CMAKE_CURRENT_SOURCE_DIR}/output/report/report.js"
             "report_css=${CMAKE_CURRENT_SOURCE_DIR}/output/report/report.css"
             "rev5_model=${CMAKE_CURRENT_SOURCE_DIR}/io/models/iscwsa-mwd-rev5.model.csv"
             "rev5_info=${CMAKE_CURRENT_SOURCE_DIR}/io/models/iscwsa-mwd-rev5.model-info.json"
             "wmm2025_cof=${CMAKE_CURRENT_SOURCE_DIR}/io/models/WMM2025.COF")
  string(REPLACE "=" ";" pair "${pair}")
  list(GET pair 0 symbol)
  list(GET pair 1 input)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${symbol}.cpp)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DSYMBOL=embedded_${symbol}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake VERBATIM)
  list(APPEND embedded ${output})
endforeach()

# The version, from project(): one definition, in a generated header.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/hddcal/core/version.hpp @ONLY)

# Layers, each using only those above it in this list (docs/architecture.md).
set(hddcal_core core/bha.cpp core/calendar_date.cpp core/calibration.cpp core/edit_distance.cpp core/error_model.cpp core/errors.cpp core/formula.cpp core/nonlinearity.cpp core/paper_table1.cpp core/pointing.cpp core/parameter_id.cpp core/recording.cpp core/sensor_model.cpp core/thermal.cpp)
set(hddcal_io io/atomic_output.cpp io/bha_json.cpp io/path_fixes.cpp io/interference_json.cpp io/calibration_json.cpp io/csv.cpp io/csv_field.cpp io/error_model_reader.cpp io/site_reference_json.cpp io/bore_stations_csv.cpp io/geomagnetic_coefficients.cpp io/plausibility.cpp io/procedure_reader.cpp io/procedure_writer.cpp io/sample_log.cpp io/sensor_log.cpp io/tracking_truth.cpp io/tracking_log.cpp io/job_spec.cpp io/json_fields.cpp io/as_built_csv.cpp io/path_csv.cpp)
set(hddcal_procedure procedure/coverage.cpp procedure/segment.cpp)
set(hddcal_estimation estimation/calibrate.cpp estimation/ellipsoid_fit.cpp estimation/general_calibrator.cpp estimation/term_search.cpp estimation/general_model.cpp estimation/general_start.cpp
    estimation/ml_calibrator.cpp estimation/paper_calibrator.cpp estimation/robust_fit.cpp
    estimation/rotations_model.cpp estimation/solver.cpp estimation/step_prediction.cpp estimation/thermal_calibrator.cpp)
set(hddcal_records records/calibration_records.cpp)
set(hddcal_navigation navigation/borepath/bore_path.cpp navigation/borepath/intersect.cpp navigation/borepath/separation.cpp navigation/borepath/well_arcs.cpp navigation/tracking/tracking_pipeline.cpp navigation/survey/survey_pipeline.cpp navigation/survey/interference.cpp navigation/survey/geomagnetic_model.cpp navigation/horizontal_ellipse.cpp navigation/borepath/path_uncertainty.cpp navigation/borepath/path_pipeline.cpp navigation/borepath/path_fusion.cpp navigation/borepath/tool_model.cpp navigation/tracking/epoch_fix.cpp navigation/survey/survey.cpp navigation/survey/survey_uncertainty.cpp navigation/tracking/tracking.cpp navigation/tracking/fix_uncertainty.cpp navigation/tracking/demodulation.cpp)
set(hddcal_job job/job.cpp)
set(hddcal_simulation simulation/bore_simulation.cpp simulation/job_simulation.cpp simulation/intersect_simulation.cpp simulation/crossing_simulation.cpp simulation/montecarlo.cpp simulation/simulation.cpp simulation/thermal_simulation.cpp)
set(hddcal_output output/export.cpp output/records_report.cpp output/job_report.cpp output/intersect_report.cpp output/segment_report.cpp output/path_report.cpp output/tracking_report.cpp output/survey_report.cpp output/report.cpp output/thermal_plot.cpp)

add_library(hddcal
  ${hddcal_core} ${hddcal_io} ${hddcal_procedure} ${hddcal_estimation} ${hddcal_records} ${hddcal_navigation} ${hddcal_job}
  ${hddcal_simulation} ${hddcal_output}
  ${embedded}
)
add_library(hddcal::hddcal ALIAS hddcal)
target_include_directories(hddcal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(hddcal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(hddcal SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(hddcal
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres muparser::muparser SQLite::SQLite3 OpenSSL::Crypto ${GeographicLib_LIBRARIES} nlohmann_json::nlohmann_json fmt::fmt FastFloat::fast_float
          $<BUILD_INTERFACE:hddcal_warnings>)
set_target_properties(hddcal PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(HDDCAL_PCH)
  target_precompile_headers(hddcal PRIVATE <Eigen/Core> <Eigen/Dense> <ceres/ceres.h> <fmt/format.h> <nlohmann/json.hpp>
                                           <functional> <map> <memory> <optional> <string> <vector>)
endif()
# The sanitizer builds (-O1 by scripts/test.sh): UBSan's checks keep Eigen's expression
# templates from inlining, and the autodiff cost functions ran 25 times slower than without
# sanitizers; at -O2 the general calibrator's Monte Carlo test takes 78 s instead of 110 s.
if(HDDCAL_SANITIZE OR HDDCAL_FUZZ)
  set_source_files_properties(estimation/general_model.cpp estimation/thermal_calibrator.cpp estimation/paper_calibrator.cpp
    navigation/survey/interference.cpp navigation/tracking/tracking.cpp PROPERTIES COMPILE_OPTIONS -O2)
endif()
# A unity build (CMAKE_UNITY_BUILD, as scripts/test.sh builds) compiles batches of files as one;
# the fuzz build's coverage allowlist (tests/fuzz/coverage_allowlist.txt) names the files the
# fuzzers search by their own paths, so there they are compiled one by one.
if(HDDCAL_FUZZ)
  set_source_files_properties(${hddcal_core} ${hddcal_io} ${hddcal_procedure} ${hddcal_navigation}
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
