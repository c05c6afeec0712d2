#include "usvs/TrackedSequence.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "ImageFile.h"
#include "usvs/Error.h"

namespace usvs {
namespace {

/** The numbers of a whitespace-separated field; empty when any word is not a finite number. */
std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream is(text);
  for (std::string w; is >> w;) {
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || !std::isfinite(v)) return {};
    out.push_back(v);
  }
  return out;
}

std::string frameKey(std::size_t n, const std::string& suffix) {
  char prefix[32];
  std::snprintf(prefix, sizeof prefix, "Seq_Frame%04zu_", n);
  return prefix + suffix;
}

}  // namespace

std::size_t TrackedSequence::validFrames() const {
  std::size_t n = 0;
  for (const TrackedFrame& f : frames) n += f.valid;
  return n;
}

TrackedSequence readTrackedSequence(const std::string& path, const std::string& transform, const GreyWindow& window,
                                    double max_bytes) {
  ImageFileReader file(path, "a tracked sequence (2D frames along the third axis)");
  const ImageGrid& grid = file.grid();
  const std::map<std::string, std::string> fields = file.fields();
  const auto orientation = fields.find("UltrasoundImageOrientation");
  if (orientation != fields.end() && orientation->second != "MF" && orientation->second != "??")
    throw InputError(path + ": UltrasoundImageOrientation", "MF (the orientation PLUS writes its sequences in)",
                     "'" + orientation->second + "'");
  TrackedSequence seq;
  seq.width = grid.size[0];
  seq.height = grid.size[1];
  const std::size_t count = std::size_t(grid.size[2]);
  for (std::size_t n = 0; n < count; ++n) {
    TrackedFrame f;
    const std::string key = frameKey(n, transform + "Transform");
    const auto matrix = fields.find(key);
    if (matrix != fields.end()) {
      const std::vector<double> m = numbers(matrix->second);
      const bool affine = m.size() == 16 && m[12] == 0 && m[13] == 0 && m[14] == 0 && m[15] == 1;
      if (!affine)
        throw InputError(path + ": " + key, "16 finite numbers, a row-major 4×4 matrix ending 0 0 0 1",
                         "'" + matrix->second + "'");
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) f.rMi(r, c) = m[std::size_t(4 * r + c)];
      const auto status = fields.find(key + "Status");
      f.valid = status == fields.end() || status->second == "OK";
    }
    const auto stamp = fields.find(frameKey(n, "Timestamp"));
    if (stamp != fields.end()) {
      const std::vector<double> t = numbers(stamp->second);
      if (t.size() != 1) throw InputError(path + ": " + stamp->first, "a number of seconds", "'" + stamp->second + "'");
      f.timestamp_s = t[0];
    }
    seq.frames.push_back(f);
  }
  if (seq.validFrames() == 0)
    throw InputError(path,
                     "at least one frame with a field " + frameKey(0, transform + "Transform") +
                         " (or of another frame) whose status is OK",
                     "none among " + std::to_string(count) + " frames");
  VolumeGeometry g;
  g.size = {grid.size[0], grid.size[1], grid.size[2]};
  checkVolumeSize(g, max_bytes, path, file.isGrey8() ? 1.0 : 1.0 + file.voxelBytes());
  seq.pixels = file.readGrey(window.min, window.max);
  return seq;
}

}  // namespace usvs
