// The native module hddcal._hddcal: the library's calibration, simulation, survey, tracking, bore
// path and reference for Python, on numpy arrays. A thin layer: every computation is the C++
// library's; the bindings only convert arrays and dicts at the edge (convert.hpp; calibrations
// travel as the JSON of docs/formats.md, parsed into plain dicts) and turn the library's typed
// errors into Python exceptions (errors.cpp). One file per domain: recordings, calibration,
// simulation, survey, tracking, path, reference, job.
#include <glog/logging.h>

#include "convert.hpp"

using namespace hddcal::python;

PYBIND11_MODULE(_hddcal, m) {
  m.doc() = "hddcal: misalignment calibration and navigation of HDD sensor units (native module).";
  // Like the CLI: Ceres' glog lines off the interpreter's stderr (the library sets no log state).
  FLAGS_minloglevel = google::GLOG_FATAL;
  FLAGS_stderrthreshold = google::GLOG_FATAL;
  register_errors(m);
  bind_recordings(m);
  bind_calibration(m);
  bind_calibration_io(m);
  bind_simulation(m);
  bind_survey(m);
  bind_tracking(m);
  bind_path(m);
  bind_reference(m);
  bind_job(m);
  bind_intersect(m);
  bind_records(m);
}
