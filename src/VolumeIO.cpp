#include "usvs/VolumeIO.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

#include <zlib.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"

namespace fs = std::filesystem;

namespace usvs {
namespace {

std::uint32_t bigEndian32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  std::istringstream is(text);
  for (std::string w; is >> w;) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(w, &used));
      if (used != w.size()) return {};
    } catch (const std::exception&) {
      return {};
    }
  }
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

void checkVolumeSize(const VolumeGeometry& g, double max_bytes, const std::string& where) {
  const double bytes = double(g.size.x()) * g.size.y() * g.size.z();
  if (bytes > max_bytes) {
    std::ostringstream os;
    os << g.size.x() << "×" << g.size.y() << "×" << g.size.z() << " voxels (" << bytes / 1048576.0 << " MiB)";
    throw InputError(where,
                     "a volume of at most volume.max_memory_mb = " + std::to_string(max_bytes / 1048576.0) + " MiB",
                     os.str());
  }
}

Volume readMetaImage(const std::string& mhd_path, double max_bytes) {
  std::ifstream in(mhd_path, std::ios::binary);
  if (!in) throw InputError(mhd_path, "a readable MetaImage .mhd file", "cannot open it");
  std::map<std::string, std::string> header;
  std::streampos data_start = 0;
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      if (trim(line).empty()) continue;
      throw InputError(mhd_path, "'Key = Value' header lines", "'" + trim(line) + "'");
    }
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    header[key] = value;
    if (key == "ElementDataFile") {
      data_start = in.tellg();
      break;
    }
  }
  auto require = [&](const std::string& key) -> const std::string& {
    const auto it = header.find(key);
    if (it == header.end()) throw InputError(mhd_path + ": " + key, "the key in the MetaImage header", "missing");
    return it->second;
  };
  auto vector3 = [&](const std::string& key, bool positive) {
    const auto v = numbers(require(key));
    const bool ok = v.size() == 3 &&
                    std::all_of(v.begin(), v.end(), [&](double x) { return std::isfinite(x) && (!positive || x > 0); });
    if (!ok)
      throw InputError(mhd_path + ": " + key, positive ? "three positive numbers" : "three numbers",
                       "'" + header[key] + "'");
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  if (require("NDims") != "3") throw InputError(mhd_path + ": NDims", "3", header["NDims"]);
  if (require("ElementType") != "MET_UCHAR")
    throw InputError(mhd_path + ": ElementType", "MET_UCHAR (8-bit B-mode)", header["ElementType"]);
  for (const char* key : {"CompressedData", "BinaryDataByteOrderMSB"})
    if (header.count(key) && header[key] != "False") throw InputError(mhd_path + ": " + key, "False", header[key]);
  if (header.count("ElementNumberOfChannels") && header["ElementNumberOfChannels"] != "1")
    throw InputError(mhd_path + ": ElementNumberOfChannels", "1", header["ElementNumberOfChannels"]);
  if (header.count("TransformMatrix")) {
    const auto m = numbers(header["TransformMatrix"]);
    const std::vector<double> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (m != identity) throw InputError(mhd_path + ": TransformMatrix", "1 0 0 0 1 0 0 0 1", header["TransformMatrix"]);
  }
  VolumeGeometry g;
  const Eigen::Vector3d dims = vector3("DimSize", true);
  for (int a = 0; a < 3; ++a) {
    if (dims(a) != std::floor(dims(a)) || dims(a) > 1e6)
      throw InputError(mhd_path + ": DimSize", "three positive integers", header["DimSize"]);
    g.size(a) = int(dims(a));
  }
  g.spacing_m = vector3(header.count("ElementSpacing") ? "ElementSpacing" : "ElementSize", true) * 1e-3;
  g.origin_m = Eigen::Vector3d::Zero();
  for (const char* key : {"Offset", "Origin", "Position"})
    if (header.count(key)) {
      g.origin_m = vector3(key, false) * 1e-3;
      break;
    }
  checkVolumeSize(g, max_bytes, mhd_path);
  const std::string data_file = require("ElementDataFile");
  Volume volume(g);
  const std::size_t bytes = g.voxelCount();
  if (data_file == "LOCAL") {
    in.clear();
    in.seekg(data_start);
    in.read(reinterpret_cast<char*>(volume.data()), std::streamsize(bytes));
    if (std::size_t(in.gcount()) != bytes)
      throw InputError(mhd_path, std::to_string(bytes) + " bytes of voxels after the header", "fewer");
    return volume;
  }
  const fs::path raw = fs::path(mhd_path).parent_path() / data_file;
  std::error_code ec;
  const auto size = fs::file_size(raw, ec);
  if (ec) throw InputError(mhd_path + ": ElementDataFile", "a readable data file", raw.string() + " cannot be read");
  if (size != bytes)
    throw InputError(raw.string(), std::to_string(bytes) + " bytes (DimSize of " + mhd_path + ")",
                     std::to_string(size) + " bytes");
  std::ifstream data(raw, std::ios::binary);
  data.read(reinterpret_cast<char*>(volume.data()), std::streamsize(bytes));
  if (std::size_t(data.gcount()) != bytes) throw InputError(raw.string(), "a readable data file", "a short read");
  return volume;
}

void writeMetaImage(const std::string& mhd_path, const Volume& volume) {
  const fs::path mhd(mhd_path);
  const fs::path raw = fs::path(mhd).replace_extension(".raw");
  const VolumeGeometry& g = volume.geometry();
  // A name of this process's own: concurrent writers of one cache entry (parallel test
  // workers, a sweep) never write into each other's temporary file.
  const std::string tmp_suffix = ".part" + std::to_string(::getpid());
  {
    std::ofstream out(raw.string() + tmp_suffix, std::ios::binary);
    out.write(reinterpret_cast<const char*>(volume.data()), std::streamsize(g.voxelCount()));
    if (!out) throw std::runtime_error("cannot write " + raw.string());
  }
  {
    std::ofstream out(mhd.string() + tmp_suffix);
    out.precision(12);
    out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        << "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
        << "Offset = " << g.origin_m.x() * 1e3 << " " << g.origin_m.y() * 1e3 << " " << g.origin_m.z() * 1e3 << "\n"
        << "CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\n"
        << "ElementSpacing = " << g.spacing_m.x() * 1e3 << " " << g.spacing_m.y() * 1e3 << " " << g.spacing_m.z() * 1e3
        << "\n"
        << "DimSize = " << g.size.x() << " " << g.size.y() << " " << g.size.z() << "\n"
        << "ElementType = MET_UCHAR\nElementDataFile = " << raw.filename().string() << "\n";
    if (!out) throw std::runtime_error("cannot write " + mhd.string());
  }
  fs::rename(raw.string() + tmp_suffix, raw);
  fs::rename(mhd.string() + tmp_suffix, mhd);
}

std::vector<unsigned char> readPngFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "a readable PNG image", "cannot open it");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  auto corrupt = [&](const std::string& what) { throw InputError(path, "a readable PNG image", what); };
  if (bytes.size() < 8 || !std::equal(signature, signature + 8, bytes.begin())) corrupt("no PNG signature");
  for (std::size_t at = 8;;) {
    if (bytes.size() - at < 12) corrupt("truncated: the file ends inside a chunk, before IEND");
    const std::uint32_t length = bigEndian32(&bytes[at]);
    if (length > bytes.size() - at - 12) corrupt("truncated: a chunk is longer than the rest of the file");
    const unsigned char* type = &bytes[at + 4];
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), type, uInt(length + 4));
    if (crc != bigEndian32(type + 4 + length))
      corrupt("chunk " + std::string(type, type + 4) + " has a wrong CRC (the file is damaged)");
    if (std::equal(type, type + 4, "IEND")) return bytes;
    at += 12 + std::size_t(length);
  }
}

Volume readPngStack(const std::string& folder, const Eigen::Vector2d& pixel_m, double spacing_m,
                    const Eigen::Vector3d& origin_m, double max_bytes) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder, "a folder of PNG slices", "no such folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (entry.is_regular_file() && ext == ".png") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(folder, "a folder of PNG slices", "no .png file in it");
  std::vector<cv::Mat1b> slices;
  for (const auto& f : files) {
    const cv::Mat image = cv::imdecode(readPngFile(f.string()), cv::IMREAD_UNCHANGED);
    if (image.empty()) throw InputError(f.string(), "a readable PNG image", "cannot decode it");
    if (image.depth() != CV_8U) throw InputError(f.string(), "an 8-bit PNG", "another bit depth");
    cv::Mat1b grey;
    if (image.channels() == 1)
      grey = image;
    else
      cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
    if (!slices.empty() && grey.size() != slices.front().size()) {
      std::ostringstream os;
      os << grey.cols << "×" << grey.rows << " px";
      throw InputError(f.string(),
                       "the size of " + files.front().filename().string() + " (" + std::to_string(slices.front().cols) +
                           "×" + std::to_string(slices.front().rows) + " px)",
                       os.str());
    }
    slices.push_back(grey);
    if (slices.size() == 1) {
      VolumeGeometry probe;
      probe.size = {grey.cols, grey.rows, int(files.size())};
      checkVolumeSize(probe, max_bytes, folder);
    }
  }
  VolumeGeometry g;
  g.size = {slices.front().cols, slices.front().rows, int(slices.size())};
  g.spacing_m = {pixel_m.x(), pixel_m.y(), spacing_m};
  g.origin_m = origin_m;
  Volume volume(g);
  const std::size_t plane = std::size_t(g.size.x()) * g.size.y();
  for (std::size_t k = 0; k < slices.size(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      std::copy(slices[k].ptr<std::uint8_t>(j), slices[k].ptr<std::uint8_t>(j) + g.size.x(),
                volume.data() + k * plane + std::size_t(j) * g.size.x());
  return volume;
}

}  // namespace usvs
