#include "usvs/BModeImage.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <gdcmAttribute.h>
#include <gdcmImageApplyLookupTable.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfFragments.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"
#include "usvs/PngFile.h"

namespace usvs {

const char* toString(PixelSizeSource source) {
  static constexpr const char* kNames[] = {"dicom_region", "pixel_spacing", "config"};
  return kNames[static_cast<int>(source)];
}

namespace {

namespace fs = std::filesystem;

/** Smallest frame [px] the contour works on. */
constexpr int kMinSide = 16;
/** Largest relative difference of a pixel's two sides for it to count as square. */
constexpr double kSquareTolerance = 0.01;

enum class FileKind { png, dicom };

FileKind fileKind(const std::string& path) {
  const std::string expected = "a PNG or DICOM B-mode image (the PNG signature, or DICM at byte 128)";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, expected, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, expected, "cannot open it");
  char head[132] = {};
  in.read(head, sizeof head);
  const std::streamsize n = in.gcount();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 8 && std::memcmp(head, kPng, 8) == 0) return FileKind::png;
  if (n >= 132 && std::memcmp(head + 128, "DICM", 4) == 0) return FileKind::dicom;
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".dcm") return FileKind::dicom;
  throw InputError(path, expected, "neither");
}

/** Pixel size [m] of a pixel whose sides are a and b (same unit, `unit_m` metres), refused
 *  unless both are positive and within kSquareTolerance; the mean of the two. */
double squarePixel(double a, double b, double unit_m, const std::string& where, const std::string& names) {
  if (!(a > 0) || !(b > 0) || !std::isfinite(a) || !std::isfinite(b)) {
    std::ostringstream got;
    got << a << " and " << b;
    throw InputError(where, names + " both > 0", got.str());
  }
  if (std::abs(a - b) > kSquareTolerance * std::max(a, b)) {
    std::ostringstream got;
    got << a << " and " << b;
    throw InputError(where, "square pixels (" + names + " within 1 %; usvs does not resample)", got.str());
  }
  return 0.5 * (a + b) * unit_m;
}

/** 255 where a colour pixel is an overlay (see kOverlayMinChroma); `colour` in any channel order. */
cv::Mat1b overlayMask(const cv::Mat3b& colour) {
  cv::Mat1b mask(colour.size());
  for (int y = 0; y < colour.rows; ++y)
    for (int x = 0; x < colour.cols; ++x) {
      const cv::Vec3b& c = colour(y, x);
      const int hi = std::max({c[0], c[1], c[2]});
      const int chroma = hi - std::min({c[0], c[1], c[2]});
      mask(y, x) = chroma >= kOverlayMinChroma && 2 * chroma >= hi ? 255 : 0;
    }
  return mask;
}

/** A frame's grey levels and its overlay mask (empty for a grey source). */
struct GreyFrame {
  cv::Mat1b grey;
  cv::Mat1b overlay;
};

GreyFrame readPng(const std::string& path) {
  const cv::Mat image = readPngImage(path);
  cv::Mat eight = image;
  if (image.depth() == CV_16U)
    image.convertTo(eight, CV_8U, 255.0 / 65535.0);  // round(v·255 / (2^16 − 1))
  else if (image.depth() != CV_8U)
    throw InputError(path, "an 8- or 16-bit PNG", "another sample type");
  GreyFrame frame;
  if (eight.channels() == 1) {
    frame.grey = eight;
  } else {
    cv::Mat3b bgr;
    if (eight.channels() == 4)
      cv::cvtColor(eight, bgr, cv::COLOR_BGRA2BGR);
    else
      bgr = eight;
    cv::cvtColor(bgr, frame.grey, cv::COLOR_BGR2GRAY);
    frame.overlay = overlayMask(bgr);
  }
  return frame;
}

/** GDCM's diagnostics go to this stream, not to stderr: the reader reports its own. */
std::ostringstream& gdcmMessages() {
  static std::ostringstream stream;
  return stream;
}

/** The value of data element (G,E) of a data set, if it is there and not empty. */
template <std::uint16_t G, std::uint16_t E>
std::optional<typename gdcm::Attribute<G, E>::ArrayType> find(const gdcm::DataSet& ds) {
  const gdcm::Tag tag(G, E);
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty()) return std::nullopt;
  gdcm::Attribute<G, E> attribute;
  attribute.SetFromDataElement(ds.GetDataElement(tag));
  return attribute.GetValue();
}

/** One item of the Sequence of Ultrasound Regions (0018,6011). */
struct UltrasoundRegion {
  int item = 0;                           ///< 1-based item number in the sequence
  long x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< RegionLocationMinX0, MinY0, MaxX1, MaxY1 [px], inclusive
  int spatial_format = 0;                 ///< RegionSpatialFormat (1: 2D)
  int data_type = 0;                      ///< RegionDataType (1: tissue)
  int units_x = 0, units_y = 0;           ///< PhysicalUnitsX/YDirection (3: cm)
  double delta_x = 0, delta_y = 0;        ///< PhysicalDeltaX/Y [units per px]
  long area() const { return std::max(0L, x1 - x0 + 1) * std::max(0L, y1 - y0 + 1); }
  cv::Rect box() const { return cv::Rect(int(x0), int(y0), int(x1 - x0 + 1), int(y1 - y0 + 1)); }
};

std::vector<UltrasoundRegion> ultrasoundRegions(const gdcm::DataSet& ds) {
  const gdcm::Tag tag(0x0018, 0x6011);
  std::vector<UltrasoundRegion> regions;
  if (!ds.FindDataElement(tag)) return regions;
  const gdcm::SmartPointer<gdcm::SequenceOfItems> items = ds.GetDataElement(tag).GetValueAsSQ();
  if (!items) return regions;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= items->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = items->GetItem(i).GetNestedDataSet();
    UltrasoundRegion r;
    r.item = int(i);
    r.spatial_format = find<0x0018, 0x6012>(item).value_or(0);
    r.data_type = find<0x0018, 0x6014>(item).value_or(0);
    r.x0 = long(find<0x0018, 0x6018>(item).value_or(0));
    r.y0 = long(find<0x0018, 0x601a>(item).value_or(0));
    r.x1 = long(find<0x0018, 0x601c>(item).value_or(0));
    r.y1 = long(find<0x0018, 0x601e>(item).value_or(0));
    r.units_x = find<0x0018, 0x6024>(item).value_or(0);
    r.units_y = find<0x0018, 0x6026>(item).value_or(0);
    r.delta_x = find<0x0018, 0x602c>(item).value_or(0.0);
    r.delta_y = find<0x0018, 0x602e>(item).value_or(0.0);
    regions.push_back(r);
  }
  return regions;
}

/** The largest 2D tissue region (the first of equal ones), if any. */
std::optional<UltrasoundRegion> tissueRegion(const std::vector<UltrasoundRegion>& regions) {
  std::optional<UltrasoundRegion> best;
  for (const UltrasoundRegion& r : regions)
    if (r.spatial_format == 1 && r.data_type == 1 && (!best || r.area() > best->area())) best = r;
  return best;
}

/** Reads the samples of a decoded DICOM pixel buffer as unsigned levels of `bits` bits
 *  (two's complement samples offset by 2^(bits−1), i.e. their sign bit flipped) and maps them to
 *  grey by round(v·255 / (2^bits − 1)). */
class SampleToGrey {
 public:
  SampleToGrey(const char* data, int bytes, int bits, bool is_signed)
      : data_(data), bytes_(bytes), mask_((1u << bits) - 1), flip_(is_signed ? 1u << (bits - 1) : 0u), lut_(mask_ + 1) {
    for (std::uint32_t v = 0; v <= mask_; ++v) lut_[v] = uchar(std::lround(v * 255.0 / mask_));
  }
  /** Grey level of sample k of the buffer. */
  uchar operator()(std::size_t k) const {
    std::uint32_t raw;
    if (bytes_ == 1) {
      raw = std::uint8_t(data_[k]);
    } else {
      std::uint16_t v;
      std::memcpy(&v, data_ + 2 * k, 2);
      raw = v;
    }
    return lut_[(raw & mask_) ^ flip_];
  }

 private:
  const char* data_;
  int bytes_;
  std::uint32_t mask_, flip_;
  std::vector<uchar> lut_;
};

/** The image of frame \p frame alone, as its own 2D image, where the pixel data are
 *  encapsulated with one fragment per frame (a compressed cine): decoding it decodes that
 *  frame's fragment only, not the whole cine. Null for other pixel data. */
gdcm::SmartPointer<gdcm::Image> singleFrame(const gdcm::Image& image, int frame) {
  const gdcm::DataElement& pixel_data = image.GetDataElement();
  const gdcm::SequenceOfFragments* fragments = pixel_data.GetSequenceOfFragments();
  if (!fragments || image.GetNumberOfDimensions() < 3 || fragments->GetNumberOfFragments() != image.GetDimension(2))
    return nullptr;
  gdcm::SmartPointer<gdcm::SequenceOfFragments> one = new gdcm::SequenceOfFragments;
  one->AddFragment(fragments->GetFragment(gdcm::SequenceOfFragments::SizeType(frame)));
  gdcm::DataElement de(pixel_data.GetTag());
  de.SetVR(pixel_data.GetVR());
  de.SetValue(*one);
  // On the heap: GDCM's codecs may hold the image by a reference-counted pointer.
  gdcm::SmartPointer<gdcm::Image> single = new gdcm::Image(image);
  single->SetNumberOfDimensions(2);
  single->SetDataElement(de);
  return single;
}

/** The grey frame `frame` of a decoded GDCM image (palette already applied). */
GreyFrame dicomFrame(const gdcm::Image& image, int frame, const std::string& path) {
  const unsigned* dims = image.GetDimensions();
  const int width = int(dims[0]), height = int(dims[1]);
  const int frames = image.GetNumberOfDimensions() >= 3 ? int(dims[2]) : 1;
  const gdcm::PixelFormat& format = image.GetPixelFormat();
  const int samples = format.GetSamplesPerPixel();
  const int allocated = format.GetBitsAllocated();
  const int stored = format.GetBitsStored();
  if ((allocated != 8 && allocated != 16) || stored < 1 || stored > allocated) {
    std::ostringstream got;
    got << "BitsAllocated " << allocated << ", BitsStored " << stored;
    throw InputError(path, "8- or 16-bit samples (BitsAllocated 8 or 16, 1 <= BitsStored <= BitsAllocated)", got.str());
  }
  std::vector<char> buffer(image.GetBufferLength());
  if (!image.GetBuffer(buffer.data()))
    throw InputError(path, "decodable DICOM pixel data", "GDCM cannot decode it (damaged or truncated file?)");
  const int bytes = allocated / 8;
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  const std::size_t frame_bytes = pixels * std::size_t(samples) * std::size_t(bytes);
  if (buffer.size() < frame_bytes * std::size_t(frames)) {
    std::ostringstream expected;
    expected << frames << " frame(s) of " << width << "x" << height << " px, " << samples << " sample(s) of " << bytes
             << " byte(s) (" << frame_bytes * std::size_t(frames) << " bytes)";
    throw InputError(path, "pixel data of " + expected.str(), std::to_string(buffer.size()) + " bytes");
  }
  const SampleToGrey grey_of(buffer.data() + frame_bytes * std::size_t(frame), bytes, stored,
                             format.GetPixelRepresentation() == 1);
  // Index of sample c of pixel i in the frame (colour-by-plane or colour-by-pixel).
  const bool planar = samples > 1 && image.GetPlanarConfiguration() == 1;
  auto at = [&](std::size_t i, int c) { return planar ? std::size_t(c) * pixels + i : i * samples + std::size_t(c); };

  using PI = gdcm::PhotometricInterpretation;
  const PI::PIType pi = image.GetPhotometricInterpretation().GetType();
  GreyFrame out;
  out.grey.create(height, width);
  if (samples == 1 && (pi == PI::MONOCHROME1 || pi == PI::MONOCHROME2)) {
    for (std::size_t i = 0; i < pixels; ++i) {
      const uchar g = grey_of(i);
      out.grey(int(i / width), int(i % width)) = pi == PI::MONOCHROME1 ? uchar(255 - g) : g;
    }
    return out;
  }
  const bool rgb = pi == PI::RGB || pi == PI::YBR_RCT || pi == PI::YBR_ICT;
  const bool ybr = pi == PI::YBR_FULL || pi == PI::YBR_FULL_422;
  if (samples != 3 || !(rgb || ybr))
    throw InputError(path,
                     "a grey or colour B-mode image (MONOCHROME1/2, RGB, YBR_FULL, YBR_FULL_422, YBR_RCT, YBR_ICT or "
                     "PALETTE COLOR)",
                     std::string("photometric interpretation ") + PI::GetPIString(pi) + " with " +
                         std::to_string(samples) + " sample(s) per pixel");
  // RGB as it is; YBR reordered to OpenCV's Y, Cr, Cb.
  cv::Mat3b colour(height, width);
  const int second = rgb ? 1 : 2, third = rgb ? 2 : 1;
  for (std::size_t i = 0; i < pixels; ++i)
    colour(int(i / width), int(i % width)) =
        cv::Vec3b(grey_of(at(i, 0)), grey_of(at(i, second)), grey_of(at(i, third)));
  if (rgb) {
    cv::cvtColor(colour, out.grey, cv::COLOR_RGB2GRAY);
    out.overlay = overlayMask(colour);
  } else {
    // Y is the luma; Cb, Cr (full range, as JPEG stores them) give the colour back for the overlay.
    cv::extractChannel(colour, out.grey, 0);
    cv::Mat3b back;
    cv::cvtColor(colour, back, cv::COLOR_YCrCb2RGB);
    out.overlay = overlayMask(back);
  }
  return out;
}

/** Refuses a file that ends inside its Pixel Data, which GDCM reads with a warning only (and a
 *  JPEG decoder may decode in part): the file must hold its preamble, meta information and every
 *  data element up to the end of the Pixel Data value or of its last fragment (lengths as read). */
void checkComplete(const gdcm::File& file, const std::string& path) {
  const gdcm::Tag pixel_data(0x7fe0, 0x0010);
  const gdcm::DataSet& ds = file.GetDataSet();
  const gdcm::FileMetaInformation& header = file.GetHeader();
  std::uintmax_t end = header.GetLength<gdcm::ExplicitDataElement>();
  if (!header.GetPreamble().IsEmpty()) end += header.GetPreamble().GetLength();
  const bool is_explicit = header.GetDataSetTransferSyntax().IsExplicit();
  for (const gdcm::DataElement& de : ds.GetDES()) {
    if (pixel_data < de.GetTag()) break;
    end += is_explicit ? de.GetLength<gdcm::ExplicitDataElement>() : de.GetLength<gdcm::ImplicitDataElement>();
  }
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size < end)
    throw InputError(path, "a complete DICOM file (" + std::to_string(end) + " bytes up to the end of its Pixel Data)",
                     std::to_string(size) + " bytes: it is truncated");
}

BModeImage readDicom(const std::string& path, int frame, double default_pixel_m) {
  gdcm::Trace::SetStream(gdcmMessages());
  gdcm::Trace::WarningOff();
  gdcm::Trace::DebugOff();
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read()) {
    gdcm::Reader plain;
    plain.SetFileName(path.c_str());
    if (plain.Read() && !plain.GetFile().GetDataSet().FindDataElement(gdcm::Tag(0x7fe0, 0x0010)))
      throw InputError(path, "a DICOM image", "no Pixel Data (7FE0,0010)");
    throw InputError(path, "a readable DICOM image", "GDCM cannot parse it (damaged or truncated file?)");
  }
  checkComplete(reader.GetFile(), path);
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Image& stored = reader.GetImage();
  const unsigned* dims = stored.GetDimensions();
  BModeImage result;
  result.frame_count = stored.GetNumberOfDimensions() >= 3 ? int(dims[2]) : 1;
  if (frame < 0 || frame >= result.frame_count)
    throw InputError("--frame " + std::to_string(frame), "a frame 0.." + std::to_string(result.frame_count - 1) + " (" +
                                                             path + " has " + std::to_string(result.frame_count) +
                                                             " frame(s))");

  const gdcm::SmartPointer<gdcm::Image> single = singleFrame(stored, frame);
  const gdcm::Image& image = single ? *single : stored;
  const int index = single ? 0 : frame;
  GreyFrame grey;
  if (image.GetPhotometricInterpretation() == gdcm::PhotometricInterpretation::PALETTE_COLOR) {
    gdcm::ImageApplyLookupTable palette;
    palette.SetInput(image);
    if (!palette.Apply()) throw InputError(path, "a usable palette (PALETTE COLOR)", "GDCM cannot apply it");
    grey = dicomFrame(palette.GetOutput(), index, path);
  } else {
    grey = dicomFrame(image, index, path);
  }
  const cv::Size size = grey.grey.size();

  const cv::Rect image_rect(0, 0, size.width, size.height);
  result.region = image_rect;
  double pixel_m = default_pixel_m;
  const std::vector<UltrasoundRegion> regions = ultrasoundRegions(ds);
  const std::optional<UltrasoundRegion> region = tissueRegion(regions);
  if (region) {
    const std::string where = path + ": ultrasound region " + std::to_string(region->item) + " (0018,6011)";
    result.region = region->box() & image_rect;
    if (region->area() == 0 || result.region.empty()) {
      std::ostringstream got;
      got << "x " << region->x0 << ".." << region->x1 << ", y " << region->y0 << ".." << region->y1;
      throw InputError(where,
                       "bounds RegionLocationMinX0..MaxX1, MinY0..MaxY1 overlapping the " + std::to_string(size.width) +
                           "x" + std::to_string(size.height) + " image",
                       got.str());
    }
    if (region->units_x == 3 && region->units_y == 3) {
      pixel_m = squarePixel(region->delta_x, region->delta_y, 1e-2, where, "PhysicalDeltaX and PhysicalDeltaY [cm]");
      result.pixel_source = PixelSizeSource::dicom_region;
    }
  }
  if (result.pixel_source == PixelSizeSource::config) {
    const gdcm::Tag tag(0x0028, 0x0030);
    if (ds.FindDataElement(tag) && !ds.GetDataElement(tag).IsEmpty()) {
      const std::string where = path + ": Pixel Spacing (0028,0030)";
      gdcm::Attribute<0x0028, 0x0030, gdcm::VR::DS, gdcm::VM::VM1_n> spacing;
      spacing.SetFromDataElement(ds.GetDataElement(tag));
      if (spacing.GetNumberOfValues() != 2)
        throw InputError(where, "two values (row and column spacing, mm)",
                         std::to_string(spacing.GetNumberOfValues()) + " value(s)");
      // 0\0 is how some writers say "unknown": the default applies then.
      if (spacing.GetValue(0) != 0 || spacing.GetValue(1) != 0) {
        pixel_m = squarePixel(spacing.GetValue(0), spacing.GetValue(1), 1e-3, where, "row and column spacing [mm]");
        result.pixel_source = PixelSizeSource::pixel_spacing;
      }
    }
  }
  ImageGeometry geometry;
  geometry.width = size.width;
  geometry.height = size.height;
  geometry.pixel_m = pixel_m;
  result.bscan = BScan(grey.grey, geometry);
  // Regions of other data than tissue or colour flow (spectral Doppler, traces, grey and colour
  // bars) are not scan.
  for (const UltrasoundRegion& r : regions)
    if (r.data_type != 1 && r.data_type != 2 && r.area() > 0) {
      if (grey.overlay.empty()) grey.overlay = cv::Mat1b::zeros(size);
      grey.overlay(r.box() & image_rect).setTo(255);
    }
  result.bscan.scan = scanMask(grey.grey, grey.overlay, result.region);
  return result;
}

}  // namespace

cv::Mat1b scanMask(const cv::Mat1b& grey, const cv::Mat1b& overlay, const cv::Rect& region) {
  const cv::Rect r = region & cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat1b mask(grey.size(), uchar(0));
  if (r.empty()) return mask;
  // (b) The black surroundings: wide dark areas (a kSurroundingsWidth square of dark pixels fits
  // in them: the opening of the dark pixels), 4-connected to the region's border.
  cv::Mat1b dark = grey(r) <= kSurroundingsMaxGrey;
  cv::morphologyEx(dark, dark, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_RECT, cv::Size(kSurroundingsWidth, kSurroundingsWidth)));
  cv::Mat1i labels;
  const int n = cv::connectedComponents(dark, labels, 4, CV_32S);
  std::vector<char> surroundings(std::size_t(n), 0);
  auto mark = [&](int y, int x) {
    if (dark(y, x)) surroundings[std::size_t(labels(y, x))] = 1;
  };
  for (int x = 0; x < r.width; ++x) mark(0, x), mark(r.height - 1, x);
  for (int y = 0; y < r.height; ++y) mark(y, 0), mark(y, r.width - 1);
  const cv::Mat1b no_overlay = overlay.empty() ? cv::Mat1b(r.size(), uchar(255)) : cv::Mat1b(overlay(r) == 0);
  cv::Mat1b candidate(r.size());
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      candidate(y, x) = no_overlay(y, x) && !(dark(y, x) && surroundings[std::size_t(labels(y, x))]) ? 255 : 0;
  // The scan: the convex hull of the echo (grey above kSurroundingsMaxGrey) in the largest
  // 8-connected part of what is left, less the overlays. Scans are convex: the hull gives back
  // the dark tissue at the scan's edge (a shadow) that looks like the surroundings.
  cv::Mat1i parts;
  cv::Mat stats, centroids;
  const int m = cv::connectedComponentsWithStats(candidate, parts, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int k = 1; k < m; ++k)
    if (best == 0 || stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = k;
  if (best == 0) return mask;
  std::vector<cv::Point> points, hull;
  cv::findNonZero((parts == best) & (grey(r) > kSurroundingsMaxGrey), points);
  cv::convexHull(points, hull);
  cv::Mat1b inside = mask(r);
  cv::fillConvexPoly(inside, hull, cv::Scalar(255));
  inside &= no_overlay;
  if (cv::countNonZero(mask) == mask.rows * mask.cols) return cv::Mat1b();
  return mask;
}

BModeImage readBModeImage(const std::string& path, int frame, double default_pixel_m) {
  BModeImage result;
  if (fileKind(path) == FileKind::dicom) {
    result = readDicom(path, frame, default_pixel_m);
  } else {
    if (frame != 0) throw InputError("--frame " + std::to_string(frame), "frame 0 (" + path + " is a PNG: one frame)");
    const GreyFrame grey = readPng(path);
    ImageGeometry geometry;
    geometry.width = grey.grey.cols;
    geometry.height = grey.grey.rows;
    geometry.pixel_m = default_pixel_m;
    result.bscan = BScan(grey.grey, geometry);
    result.region = cv::Rect(0, 0, geometry.width, geometry.height);
    result.bscan.scan = scanMask(grey.grey, grey.overlay, result.region);
  }
  const cv::Size size = result.bscan.pixels.size();
  if (size.width < kMinSide || size.height < kMinSide)
    throw InputError(path, "an image of at least 16x16 pixels",
                     std::to_string(size.width) + "x" + std::to_string(size.height));
  return result;
}

}  // namespace usvs
