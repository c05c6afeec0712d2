#include "ImageFile.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include <itkImageIOBase.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include "usvs/Error.h"

namespace fs = std::filesystem;

namespace usvs {
namespace {

/** The image IOs of the formats usvs reads and writes, in the order they are tried. */
std::vector<itk::ImageIOBase::Pointer> imageIOs() {
  return {itk::MetaImageIO::New().GetPointer(), itk::NrrdImageIO::New().GetPointer(),
          itk::NiftiImageIO::New().GetPointer()};
}

/** Catches what ITK's format libraries print on std::cerr (MetaIO does) while it lives, so
 *  that a bad file gives one message, not a message and a trail of library complaints. */
class CerrCapture {
 public:
  CerrCapture() : saved_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(saved_); }
  CerrCapture(const CerrCapture&) = delete;
  CerrCapture& operator=(const CerrCapture&) = delete;
  /** The non-blank lines caught, trimmed, on one line (empty when nothing was printed). */
  std::string text() const {
    std::istringstream is(text_.str());
    std::string out;
    for (std::string line; std::getline(is, line);) {
      const auto b = line.find_first_not_of(" \t\r");
      if (b != std::string::npos) out += (out.empty() ? "" : " ") + line.substr(b);
    }
    return out;
  }

 private:
  std::ostringstream text_;
  std::streambuf* saved_;
};

/** An ITK exception's description on one line: its first line without the "ITK ERROR:
 *  Class(0x…): " prefix and, when the format library added more, its last line (the cause);
 *  then what the library printed. */
std::string itkMessage(const itk::ExceptionObject& e, const CerrCapture& capture) {
  std::vector<std::string> lines;
  std::istringstream is(e.GetDescription());
  for (std::string line; std::getline(is, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  std::string text = lines.empty() ? "an ITK error" : lines.front();
  if (text.rfind("ITK ERROR: ", 0) == 0) {
    const auto colon = text.find("): ");
    text = colon == std::string::npos ? text.substr(11) : text.substr(colon + 3);
  }
  if (lines.size() > 1) text += " " + lines.back().substr(lines.back().find_first_not_of(" \t"));
  const std::string printed = capture.text();
  return printed.empty() ? text : text + " (" + printed + ")";
}

/** The format a file name's extension promises ("" for none usvs reads). */
std::string formatOfName(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), ::tolower);
  auto ends = [&](const std::string& e) { return name.size() > e.size() && name.rfind(e) == name.size() - e.size(); };
  if (ends(".mhd") || ends(".mha")) return "MetaImage";
  if (ends(".nrrd") || ends(".nhdr")) return "NRRD";
  if (ends(".nii") || ends(".nii.gz")) return "NIfTI";
  return "";
}

const char* typeName(itk::IOComponentEnum t) {
  switch (t) {
    case itk::IOComponentEnum::UCHAR: return "8-bit unsigned";
    case itk::IOComponentEnum::CHAR: return "8-bit signed";
    case itk::IOComponentEnum::USHORT: return "16-bit unsigned";
    case itk::IOComponentEnum::SHORT: return "16-bit signed";
    case itk::IOComponentEnum::UINT: return "32-bit unsigned";
    case itk::IOComponentEnum::INT: return "32-bit signed";
    case itk::IOComponentEnum::FLOAT: return "32-bit float";
    case itk::IOComponentEnum::DOUBLE: return "64-bit float";
    default: return nullptr;
  }
}

/** Voxels of type T read by \p io, mapped to grey by the window [lo, hi]. */
template <class T>
std::vector<std::uint8_t> readMapped(itk::ImageIOBase& io, std::size_t n, std::optional<double> lo,
                                     std::optional<double> hi) {
  std::vector<T> values(n);
  io.Read(values.data());
  double dmin = std::numeric_limits<double>::infinity(), dmax = -dmin;
  if (!lo || !hi)
    for (const T v : values)
      if (std::isfinite(double(v))) dmin = std::min(dmin, double(v)), dmax = std::max(dmax, double(v));
  const double wmin = lo.value_or(std::isfinite(dmin) ? dmin : 0.0);
  const double wmax = hi.value_or(std::isfinite(dmax) ? dmax : 0.0);
  std::vector<std::uint8_t> out(n);
  if (!(wmax > wmin)) {
    for (std::size_t q = 0; q < n; ++q) out[q] = double(values[q]) >= wmax ? 255 : 0;
    return out;
  }
  const double scale = 255.0 / (wmax - wmin);
  for (std::size_t q = 0; q < n; ++q) {
    const double g = (double(values[q]) - wmin) * scale;
    out[q] = std::isnan(g) ? 0 : std::uint8_t(std::lround(std::clamp(g, 0.0, 255.0)));
  }
  return out;
}

}  // namespace

struct ImageFileReader::Io {
  itk::ImageIOBase::Pointer io;
};

ImageFileReader::ImageFileReader(const std::string& path, const std::string& what)
    : io_(std::make_unique<Io>()), path_(path), what_(what) {
  itk::Object::GlobalWarningDisplayOff();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, what, "no such file");
  for (auto& io : imageIOs())
    if (io->CanReadFile(path.c_str())) {
      io_->io = io;
      break;
    }
  if (!io_->io) {
    const std::string format = formatOfName(path);
    if (!format.empty())
      throw InputError(path, "a " + format + " header of " + what, "a file ITK's " + format + " reader does not read");
    throw InputError(path, what + " in a format ITK reads (.mhd/.mha, .nrrd/.nhdr, .nii/.nii.gz)",
                     "a file none of them reads (extension '" + fs::path(path).extension().string() + "')");
  }
  itk::ImageIOBase& io = *io_->io;
  {
    CerrCapture capture;
    try {
      io.SetFileName(path);
      io.ReadImageInformation();
    } catch (const itk::ExceptionObject& e) {
      throw InputError(path, "a readable header of " + what, itkMessage(e, capture));
    }
    if (!capture.text().empty()) throw InputError(path, "a readable header of " + what, capture.text());
  }
  const unsigned dims = io.GetNumberOfDimensions();
  if (dims != 3) throw InputError(path, what + " (3 dimensions)", std::to_string(dims) + " dimensions");
  if (io.GetNumberOfComponents() != 1)
    throw InputError(path, what + " of one value per voxel (grey)",
                     std::to_string(io.GetNumberOfComponents()) + " components per voxel");
  if (!typeName(io.GetComponentType()))
    throw InputError(path, "voxels of 8, 16 or 32-bit integers or 32 or 64-bit floats",
                     itk::ImageIOBase::GetComponentTypeAsString(io.GetComponentType()));
  for (unsigned a = 0; a < 3; ++a) {
    const auto size = io.GetDimensions(a);
    if (size < 1 || size > 1000000)
      throw InputError(path, "1 to 1000000 voxels along each axis",
                       std::to_string(size) + " along axis " + std::to_string(a));
    grid_.size[a] = int(size);
    grid_.spacing_mm[a] = io.GetSpacing(a);
    grid_.origin_mm[a] = io.GetOrigin(a);
    const std::vector<double> d = io.GetDirection(a);
    for (unsigned b = 0; b < 3; ++b) grid_.direction[3 * a + b] = d[b];
  }
}

ImageFileReader::~ImageFileReader() = default;

bool ImageFileReader::isGrey8() const { return io_->io->GetComponentType() == itk::IOComponentEnum::UCHAR; }

int ImageFileReader::voxelBytes() const { return int(io_->io->GetComponentSize()); }

std::string ImageFileReader::voxelType() const { return typeName(io_->io->GetComponentType()); }

std::map<std::string, std::string> ImageFileReader::fields() const {
  std::map<std::string, std::string> out;
  const itk::MetaDataDictionary& dict = io_->io->GetMetaDataDictionary();
  for (const std::string& key : dict.GetKeys()) {
    std::string value;
    if (itk::ExposeMetaData<std::string>(dict, key, value)) out[key] = value;
  }
  return out;
}

std::vector<std::uint8_t> ImageFileReader::readGrey(std::optional<double> lo, std::optional<double> hi) {
  itk::ImageIOBase& io = *io_->io;
  itk::ImageIORegion region(3);
  for (unsigned a = 0; a < 3; ++a) region.SetSize(a, grid_.size[a]);
  io.SetIORegion(region);
  const std::size_t n = std::size_t(grid_.size[0]) * grid_.size[1] * grid_.size[2];
  const std::string expected = "the " + voxelType() + " voxels of " + what_ + " that the header describes";
  CerrCapture capture;
  std::vector<std::uint8_t> out;
  try {
    switch (io.GetComponentType()) {
      case itk::IOComponentEnum::UCHAR:
        out.resize(n);
        io.Read(out.data());
        break;
      case itk::IOComponentEnum::CHAR: out = readMapped<std::int8_t>(io, n, lo, hi); break;
      case itk::IOComponentEnum::USHORT: out = readMapped<std::uint16_t>(io, n, lo, hi); break;
      case itk::IOComponentEnum::SHORT: out = readMapped<std::int16_t>(io, n, lo, hi); break;
      case itk::IOComponentEnum::UINT: out = readMapped<std::uint32_t>(io, n, lo, hi); break;
      case itk::IOComponentEnum::INT: out = readMapped<std::int32_t>(io, n, lo, hi); break;
      case itk::IOComponentEnum::FLOAT: out = readMapped<float>(io, n, lo, hi); break;
      default: out = readMapped<double>(io, n, lo, hi); break;  // the constructor refused every other type
    }
  } catch (const itk::ExceptionObject& e) {
    throw InputError(path_, expected, itkMessage(e, capture));
  }
  // ITK 5.2's MetaImage reader reports short or undecodable data only on std::cerr
  // ("M_ReadElementsData: data not read completely") and returns as if it had read them.
  const std::string printed = capture.text();
  if (!printed.empty()) throw InputError(path_, expected, printed);
  return out;
}

bool canWriteImageFile(const std::string& path) {
  for (auto& io : imageIOs())
    if (io->CanWriteFile(path.c_str())) return true;
  return false;
}

void writeGreyImage(const std::string& path, const ImageGrid& grid, const std::uint8_t* voxels) {
  itk::ImageIOBase::Pointer io;
  for (auto& candidate : imageIOs())
    if (candidate->CanWriteFile(path.c_str())) {
      io = candidate;
      break;
    }
  if (!io) throw InputError(path, "a file name ending .mhd, .mha, .nrrd, .nhdr, .nii or .nii.gz");
  const fs::path target = fs::absolute(path);
  // A folder of this process's own beside the target: concurrent writers of one cache entry
  // (parallel test workers, a sweep) never write into each other's files, and a header and
  // its data file (.mhd + .raw) keep the names they refer to each other by.
  const fs::path tmp =
      target.parent_path() / (".usvs_part" + std::to_string(::getpid()) + "_" + target.filename().string());
  fs::remove_all(tmp);
  fs::create_directory(tmp);
  io->SetNumberOfDimensions(3);
  io->SetPixelType(itk::IOPixelEnum::SCALAR);
  io->SetComponentType(itk::IOComponentEnum::UCHAR);
  io->SetNumberOfComponents(1);
  itk::ImageIORegion region(3);
  for (unsigned a = 0; a < 3; ++a) {
    io->SetDimensions(a, grid.size[a]);
    io->SetSpacing(a, grid.spacing_mm[a]);
    io->SetOrigin(a, grid.origin_mm[a]);
    io->SetDirection(a, std::vector<double>(grid.direction.begin() + 3 * a, grid.direction.begin() + 3 * a + 3));
    region.SetSize(a, grid.size[a]);
  }
  io->SetIORegion(region);
  io->SetFileName((tmp / target.filename()).string());
  {
    CerrCapture capture;
    try {
      io->Write(voxels);
    } catch (const itk::ExceptionObject& e) {
      fs::remove_all(tmp);
      throw std::runtime_error("cannot write " + path + ": " + itkMessage(e, capture));
    }
  }
  // The data file first (.raw), the header last, so that a reader finding the header finds its data.
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(tmp)) files.push_back(entry.path());
  std::stable_partition(files.begin(), files.end(),
                        [&](const fs::path& f) { return f.filename() != target.filename(); });
  for (const fs::path& f : files) fs::rename(f, target.parent_path() / f.filename());
  fs::remove_all(tmp);
}

}  // namespace usvs
