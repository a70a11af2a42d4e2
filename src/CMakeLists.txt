add_library(hddcal
  calibration.cpp
  coverage.cpp
  csv.cpp
  errors.cpp
  export.cpp
  io_calibration.cpp
  io_procedure.cpp
  io_sensor_log.cpp
  ml_calibrator.cpp
  ml_model.cpp
  montecarlo.cpp
  observability.cpp
  paper_calibrator.cpp
  recording.cpp
  sensor_model.cpp
  simulation.cpp
  survey.cpp
  tracking.cpp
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
