// The driller's screen (docs/steer.md): the live job's state as JSON (`hddcal.steer.v1`), and
// the page that shows it, self-contained (its script and style inline, nothing fetched from
// elsewhere), following the state as the server pushes it (server-sent events).
#pragma once

#include <string>

#include "hddcal/job/live_job.hpp"

namespace hddcal {

/// The state: when it was made and how long it took, the last input error, each station's
/// position and offset from the plan with its 95 % band, the plan, the bit and one rod ahead,
/// the steer back, every utility's least SF and level, each coil's verdict, the QC and the
/// interference estimate, the reference. Every key names its unit.
std::string steer_state_json(const LiveJob& live);
/// The same of a job's result and its picture (state 1, made now): for a page written with its
/// state (`hddcal job --report`'s steer.html).
std::string steer_state_json(const JobResult& result, const SteerPicture& picture);

/// The page. Without `state` it follows a server's state (`steer`); with it (steer_state_json's
/// text) the page shows that state alone, embedded, and asks nothing of any server.
std::string steer_page_html(const std::string& title, const std::string& state = "");

}  // namespace hddcal
