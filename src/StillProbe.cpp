#include "usvs/StillProbe.h"

#include <limits>
#include <stdexcept>

namespace usvs {

StillProbe::StillProbe(const std::string& commands_csv) : out_(commands_csv) {
  if (!out_) throw std::runtime_error("cannot write " + commands_csv);
  out_.precision(std::numeric_limits<double>::max_digits10);
  out_ << "iter,vx,vy,vz,wx,wy,wz" << std::endl;
}

void StillProbe::command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) {
  out_ << iteration;
  for (int i = 0; i < 6; ++i) out_ << "," << v(i);
  out_ << std::endl;  // flushed: a killed replay leaves every completed row
  wMp_ = wMp;
}

void StillProbe::stop(int, RunStatus, const std::string&) { out_.flush(); }

}  // namespace usvs
