// Calibrates a procedure recording with an installed hddcal and prints the angles.
#include <hddcal/hddcal.hpp>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer PROCEDURE.csv\n";
    return 2;
  }
  try {
    const hddcal::Recording rec = hddcal::read_procedure(argv[1]);
    const hddcal::Calibration cal = hddcal::calibrate(rec);  // ml, the default method
    for (const auto& t : cal.triads)
      std::cout << t.triad.name << ": azimuth " << hddcal::rad2deg(t.angles_rad[0]) << " deg, pitch "
                << hddcal::rad2deg(t.angles_rad[1]) << " deg, roll " << hddcal::rad2deg(t.angles_rad[2])
                << " deg\n";
  } catch (const hddcal::Error& e) {
    std::cerr << "consumer: " << e.what() << "\n";
    return 1;
  }
  std::cout << "hddcal " << hddcal::kVersion << "\n";
  return 0;
}
