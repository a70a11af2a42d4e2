#include "hddcal/core/paper_table1.hpp"

namespace hddcal {

const std::vector<PaperTableRow>& paper_table1() {
  static const std::vector<PaperTableRow> rows{
      {"acc", {-2.4, 0.1, 0.0}}, {"mag1", {0.6, 1.0, -3.0}}, {"mag2", {-0.1, 0.2, 3.1}}};
  return rows;
}

}  // namespace hddcal
