#include "record_budget.hpp"

#include <cmath>
#include <sstream>

namespace qsscontrol {

void RecordBudget::exceeded(double time) const {
  std::ostringstream msg;
  msg.precision(6);
  msg << "the run's record outgrew its memory budget of " << format_bytes(static_cast<double>(limit_))
      << " at t = " << time << " s (" << format_bytes(static_cast<double>(used_)) << " recorded)";
  if (!advice_.empty()) msg << ": " << advice_;
  throw MemoryBudgetError(msg.str());
}

std::string format_bytes(double bytes) {
  const char* units[] = {"bytes", "kB", "MB", "GB", "TB", "PB", "EB"};
  int unit = 0;
  while (std::abs(bytes) >= 1000.0 && unit < 6) {
    bytes /= 1000.0;
    ++unit;
  }
  std::ostringstream out;
  out.precision(unit == 0 ? 0 : 3);
  out << std::fixed << bytes;
  std::string text = out.str();
  if (unit > 0) {  // 5.930 -> 5.93, 12.000 -> 12
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  return text + " " + units[unit];
}

}  // namespace qsscontrol
