// libFuzzer target: the JOB.json reader (hddcal.job.v1) on arbitrary bytes: every key checked,
// an unknown key refused with the nearest known one, never a crash.
#include "fuzz_reader.hpp"
#include "hddcal/io/job_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    const hddcal::JobSpec job = hddcal::parse_job_spec(text, "fuzz.json", "/fuzz");
    return static_cast<int>(job.coils.size());
  });
}
