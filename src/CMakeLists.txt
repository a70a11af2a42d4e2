# Resources of the HTML report, compiled in: Chart.js from Debian's libjs-chart.js (MIT; its
# licence banner stays in the file) and the report's own script.
find_file(HDDCAL_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH REQUIRED
          DOC "Chart.js UMD bundle (Debian: libjs-chart.js)")
set(embedded)
foreach(pair "chartjs=${HDDCAL_CHARTJS}" "report_js=${CMAKE_CURRENT_SOURCE_DIR}/report/report.js"
             "report_css=${CMAKE_CURRENT_SOURCE_DIR}/report/report.css")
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

add_library(hddcal
  calibration.cpp
  coverage.cpp
  csv.cpp
  ellipsoid_fit.cpp
  errors.cpp
  export.cpp
  general_calibrator.cpp
  general_model.cpp
  io_calibration.cpp
  io_procedure.cpp
  io_sensor_log.cpp
  io_truth.cpp
  ml_calibrator.cpp
  ml_model.cpp
  montecarlo.cpp
  observability.cpp
  paper_calibrator.cpp
  recording.cpp
  report.cpp
  segment.cpp
  sensor_model.cpp
  simulation.cpp
  step_fits.cpp
  survey.cpp
  tracking.cpp
  ${embedded}
)
add_library(hddcal::hddcal ALIAS hddcal)
target_include_directories(hddcal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hddcal
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres nlohmann_json::nlohmann_json fmt::fmt FastFloat::fast_float
          $<BUILD_INTERFACE:hddcal_warnings>)
set_target_properties(hddcal PROPERTIES POSITION_INDEPENDENT_CODE ON)
