# libFuzzer targets, one per reader (clang only: -DHDDCAL_FUZZ=ON with CMAKE_CXX_COMPILER=clang++).
# The whole build then carries ASan + UBSan, and libFuzzer's coverage where the fuzzers search
# (coverage_allowlist.txt); scripts/fuzz.sh
# runs each target for a bounded time on a copy of its corpus (tests/fuzz/corpus/NAME).
foreach(target procedure sensor_log calibration_json tracking_truth error_model bore_stations site_reference
               tracking_log segment_log geomagnetic_coefficients bha_json interference_json path_fixes interference as_built job_spec path_csv
               iaga2002)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE hddcal::hddcal)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  # One file each, compiled as itself: the allowlist names it by its path.
  set_target_properties(fuzz_${target} PROPERTIES UNITY_BUILD OFF)
endforeach()
