// Reading and writing the files of formats.md: every reader and writer of the io layer.
// Every reader throws InputError naming the file, the line and the column of the first
// problem; no reader modifies its input. Writers go through a temporary file renamed into
// place, so a failure never leaves a partial output.
#pragma once

#include "hddcal/io/atomic_output.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/io/procedure_reader.hpp"
#include "hddcal/io/sample_log.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/io/tracking_log.hpp"
#include "hddcal/io/tracking_truth.hpp"
