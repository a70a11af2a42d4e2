// A simulated job written to a folder of its own for a benchmark (removed with it): about
// `stations` stations 9.6 m apart, two poles of interference, a coil every `coil_spacing_m`.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "hddcal/simulation/job_simulation.hpp"

namespace hddcal::bench {

struct JobFolder {
  std::filesystem::path dir;
  JobFolder(std::uint64_t seed, long stations, double coil_spacing_m, const std::string& tag) {
    JobSimSpec spec;
    spec.seed = seed;
    spec.poles = 2;
    spec.spacing_m = 9.6;
    spec.length_m = static_cast<double>(stations) * spec.spacing_m * 0.99;  // ≈ `stations` stations
    spec.coil_spacing_m = coil_spacing_m > 0 ? coil_spacing_m : spec.length_m / 2;
    dir = std::filesystem::temp_directory_path() / ("hddcal_bench_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(stations));
    write_simulated_job(simulate_job(spec), dir);
  }
  ~JobFolder() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  JobFolder(const JobFolder&) = delete;
  JobFolder& operator=(const JobFolder&) = delete;
};

}  // namespace hddcal::bench
