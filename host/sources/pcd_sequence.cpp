#include "adhuc/sources/pcd_sequence.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/lzf_image_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;

namespace adhuc::pcd {

namespace {

// PCL prints its own errors to stderr; ours carry the file name instead.
void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

bool hasField(const pcl::PCLPointCloud2& c, const std::string& name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// Least squares for u = f * (x / z) + c over the finite points of one axis.
bool fitAxis(const std::vector<double>& ratio, const std::vector<double>& pixel, double& f,
             double& c) {
  const double n = double(ratio.size());
  if (n < 100) return false;
  double sr = 0, sp = 0, srr = 0, srp = 0;
  for (std::size_t i = 0; i < ratio.size(); ++i) {
    sr += ratio[i], sp += pixel[i], srr += ratio[i] * ratio[i], srp += ratio[i] * pixel[i];
  }
  const double det = n * srr - sr * sr;
  if (!(std::abs(det) > 1e-12)) return false;
  f = (n * srp - sr * sp) / det;
  c = (sp - f * sr) / n;
  return std::isfinite(f) && std::isfinite(c) && f > 0;
}

// PCL's reader trusts the header and the compressed sizes it finds, and
// crashes on a truncated or inconsistent file; this checks both against the
// file first, so PCL only ever sees a file whose payload is where the header
// says (PCD v0.7: pointclouds.org/documentation/tutorials/pcd_file_format).
void checkPcdLayout(const std::string& bytes, const std::string& where) {
  std::size_t pos = 0, pointSize = 0, nfields = 0;
  std::uint64_t width = 0, height = 0, points = 0;
  std::vector<std::size_t> sizes, counts;
  std::string data;
  auto fail = [&](const std::string& what) -> void {
    throw DataError(where + ": not a readable PCD file (" + what + ")");
  };
  auto number = [&](const std::string& key, const std::string& v) {
    try {
      std::size_t used = 0;
      const unsigned long long n = std::stoull(v, &used);
      if (used == v.size()) return std::uint64_t(n);
    } catch (const std::exception&) {
    }
    fail(key + " \"" + v.substr(0, 20) + "\" is not a count");
    return std::uint64_t(0);
  };
  while (data.empty()) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos || eol - pos > 4096) fail("header ends before DATA");
    std::string line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // The header is ASCII text; PCL's own parser crashes on some other bytes
    // in it (found by fuzzing, docs/reliability.md).
    if (!std::all_of(line.begin(), line.end(),
                     [](unsigned char c) { return c == '\t' || (c >= 0x20 && c < 0x7f); }))
      fail("a header line holds bytes that are not ASCII text");
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> tok;
    for (std::size_t i = 0; i < line.size();) {
      const std::size_t j = line.find_first_of(" \t", i);
      const std::size_t e = j == std::string::npos ? line.size() : j;
      if (e > i) tok.push_back(line.substr(i, e - i));
      i = e + 1;
    }
    if (tok.empty()) continue;
    const std::string& key = tok[0];
    if (key == "FIELDS")
      nfields = tok.size() - 1;
    else if (key == "SIZE")
      for (std::size_t i = 1; i < tok.size(); ++i)
        sizes.push_back(std::size_t(number(key, tok[i])));
    else if (key == "COUNT")
      for (std::size_t i = 1; i < tok.size(); ++i)
        counts.push_back(std::size_t(number(key, tok[i])));
    else if (key == "WIDTH" && tok.size() == 2)
      width = number(key, tok[1]);
    else if (key == "HEIGHT" && tok.size() == 2)
      height = number(key, tok[1]);
    else if (key == "POINTS" && tok.size() == 2)
      points = number(key, tok[1]);
    else if (key == "DATA" && tok.size() == 2)
      data = tok[1];
    else if (key != "VERSION" && key != "TYPE" && key != "VIEWPOINT")
      fail("unknown header line \"" + line.substr(0, 20) + "\"");
  }
  if (nfields == 0 || sizes.size() != nfields) fail("FIELDS and SIZE disagree");
  if (counts.empty()) counts.assign(nfields, 1);
  if (counts.size() != nfields) fail("FIELDS and COUNT disagree");
  for (std::size_t i = 0; i < nfields; ++i) {
    if (sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8)
      fail("a SIZE is not 1, 2, 4 or 8");
    if (counts[i] < 1 || counts[i] > 4096) fail("a COUNT is out of range");
    pointSize += sizes[i] * counts[i];
  }
  if (width == 0 || height == 0 || width > 100000000 || height > 100000000 ||
      width * height > 100000000)
    fail("WIDTH x HEIGHT out of range");
  if (points != width * height)
    fail("POINTS " + std::to_string(points) + " != WIDTH x HEIGHT " +
         std::to_string(width * height));
  const std::uint64_t payload = points * pointSize;
  if (data == "binary") {
    if (bytes.size() - pos < payload)
      fail("binary data shorter than POINTS x point size (truncated)");
  } else if (data == "binary_compressed") {
    if (bytes.size() - pos < 8) fail("compressed data header missing (truncated)");
    std::uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, bytes.data() + pos, 4);
    std::memcpy(&unpacked, bytes.data() + pos + 4, 4);
    if (unpacked != payload)
      fail("compressed data unpacks to " + std::to_string(unpacked) + " bytes, POINTS need " +
           std::to_string(payload));
    if (bytes.size() - pos - 8 < packed)
      fail("compressed data shorter than its header says (truncated)");
  } else if (data == "ascii") {
    // One line per point, one number per value (PCL reads past the end of a
    // short file; seen by fuzzing, docs/reliability.md).
    std::size_t values = 0;
    for (std::size_t c : counts) values += c;
    std::uint64_t lines = 0;
    while (pos < bytes.size() && lines < points) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = bytes.size();
      std::size_t tokens = 0;
      for (std::size_t i = pos; i < eol;) {
        const std::size_t j = bytes.find_first_of(" \t\r", i);
        const std::size_t e = j == std::string::npos || j > eol ? eol : j;
        if (e > i) {
          const std::string token = bytes.substr(i, e - i);
          char* end = nullptr;
          std::strtod(token.c_str(), &end);
          if (end != token.c_str() + token.size())
            fail("point " + std::to_string(lines) + ": \"" + token.substr(0, 20) +
                 "\" is not a number");
          ++tokens;
        }
        i = e + 1;
      }
      pos = eol + 1;
      if (tokens == 0) continue;  // blank line
      if (tokens != values)
        fail("point " + std::to_string(lines) + " has " + std::to_string(tokens) +
             " values, FIELDS and COUNT say " + std::to_string(values));
      ++lines;
    }
    if (lines < points)
      fail("ascii data has " + std::to_string(lines) + " points, POINTS says " +
           std::to_string(points) + " (truncated)");
  } else {
    fail("DATA " + data + " is not ascii, binary or binary_compressed");
  }
}

}  // namespace

CloudFrame readOrganizedPcd(const fs::path& file) {
  quietPcl();
  const std::string where = file.string();
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw DataError(where + ": missing");
  {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), {}};
    checkPcdLayout(bytes, where);
  }
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(where, blob) < 0)
    throw DataError(where +
                    ": not a readable PCD file (bad header, wrong point count, or truncated data)");
  if (blob.height <= 1)
    throw DataError(where + ": not organized (height " + std::to_string(blob.height) +
                    "); a frame needs an organized cloud, e.g. 640x480");
  for (const char* f : {"x", "y", "z"})
    if (!hasField(blob, f)) throw DataError(where + ": field " + f + " missing");
  const bool color = hasField(blob, "rgb") || hasField(blob, "rgba");
  pcl::PointCloud<pcl::PointXYZRGBA> cloud;
  if (color) {
    pcl::fromPCLPointCloud2(blob, cloud);
  } else {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    pcl::fromPCLPointCloud2(blob, xyz);
    pcl::copyPointCloud(xyz, cloud);
  }
  if (cloud.width != blob.width || cloud.height != blob.height ||
      cloud.size() != std::size_t(blob.width) * blob.height)
    throw DataError(where + ": point count does not match " + std::to_string(blob.width) + "x" +
                    std::to_string(blob.height));

  CloudFrame out;
  RgbdFrame& f = out.frame;
  const int w = int(cloud.width), h = int(cloud.height);
  f.depthM = Image<float>(w, h);
  if (color) f.color = Image<Rgb8>(w, h);
  std::vector<double> rx, px, ry, py;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto& p = cloud.at(x, y);
      if (color) f.color.at(x, y) = {p.r, p.g, p.b};
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
      f.depthM.at(x, y) = p.z;
      ++out.finitePoints;
      rx.push_back(double(p.x) / p.z), px.push_back(x);
      ry.push_back(double(p.y) / p.z), py.push_back(y);
    }
  CameraIntrinsics cam;
  cam.width = w;
  cam.height = h;
  if (!fitAxis(rx, px, cam.fx, cam.cx) || !fitAxis(ry, py, cam.fy, cam.cy))
    throw DataError(where + ": too few finite points (" + std::to_string(out.finitePoints) +
                    ") to recover the camera intrinsics");
  out.intrinsicsEstimated = true;
  f.camera = cam;
  return out;
}

PcdSequenceSource::PcdSequenceSource(const fs::path& folder) : folder_(folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw DataError(folder.string() + ": not a folder");
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().extension() == ".pcd") files_.push_back(e.path());
  std::sort(files_.begin(), files_.end());
  if (files_.empty()) throw DataError(folder.string() + ": no .pcd files");
  camera_ = readOrganizedPcd(files_.front()).frame.camera;
}

std::optional<RgbdFrame> PcdSequenceSource::read() {
  if (cursor_ >= files_.size()) return std::nullopt;
  CloudFrame c = readOrganizedPcd(files_[cursor_]);
  if (c.frame.depthM.width() != camera_.width || c.frame.depthM.height() != camera_.height)
    throw DataError(files_[cursor_].string() + ": frame " + std::to_string(cursor_) + " is " +
                    std::to_string(c.frame.depthM.width()) + "x" +
                    std::to_string(c.frame.depthM.height()) + ", the sequence is " +
                    std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  c.frame.camera = camera_;
  c.frame.index = std::int64_t(cursor_);
  c.frame.timestampS = double(cursor_) / camera_.fps;
  ++cursor_;
  return std::move(c.frame);
}

GrabberSequenceSource::GrabberSequenceSource(const fs::path& folder) : folder_(folder) {
  quietPcl();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw DataError(folder.string() + ": not a folder");
  std::size_t tiff = 0, lzf = 0;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    for (const char* suffix : {"_depth.tiff", "_depth.pclzf"})
      if (n.ends_with(suffix)) {
        stems_.push_back(n.substr(0, n.size() - std::strlen(suffix)));
        (std::string(suffix) == "_depth.tiff" ? tiff : lzf) += 1;
      }
  }
  if (stems_.empty()) throw DataError(folder.string() + ": no frame_*_depth.tiff or .pclzf files");
  if (tiff && lzf) throw DataError(folder.string() + ": mixes .tiff and .pclzf frames");
  lzf_ = lzf > 0;
  std::sort(stems_.begin(), stems_.end());  // the stems carry ISO times
  if (lzf_) {
    const fs::path xml = folder / (stems_.front() + ".xml");
    pcl::io::LZFDepth16ImageReader depth;
    if (!depth.readParameters(xml.string()))
      throw DataError(xml.string() + ": cannot read the depth intrinsics");
    const auto& p = depth.getParameters();
    camera_.fx = p.focal_length_x, camera_.fy = p.focal_length_y;
    camera_.cx = p.principal_point_x, camera_.cy = p.principal_point_y;
  } else {
    camera_.cx = 320.0, camera_.cy = 240.0;  // PCL ImageGrabber's defaults
  }
  const RgbdFrame first = *GrabberSequenceSource(*this).next();
  camera_.width = first.depthM.width();
  camera_.height = first.depthM.height();
}

std::optional<RgbdFrame> GrabberSequenceSource::read() {
  if (cursor_ >= stems_.size()) return std::nullopt;
  const std::string stem = stems_[cursor_];
  RgbdFrame f;
  f.index = std::int64_t(cursor_);
  f.timestampS = double(cursor_) / camera_.fps;
  f.camera = camera_;
  if (lzf_) {
    const fs::path dpath = folder_ / (stem + "_depth.pclzf"),
                   cpath = folder_ / (stem + "_rgb.pclzf");
    pcl::io::LZFDepth16ImageReader dr;
    dr.readParameters((folder_ / (stem + ".xml")).string());
    pcl::PointCloud<pcl::PointXYZ> xyz;
    if (!dr.read(dpath.string(), xyz) || xyz.height <= 1)
      throw DataError(dpath.string() + ": frame " + std::to_string(cursor_) +
                      ": not a readable PCLZF depth image");
    f.depthM = Image<float>(int(xyz.width), int(xyz.height));
    for (int y = 0; y < int(xyz.height); ++y)
      for (int x = 0; x < int(xyz.width); ++x) {
        const float z = xyz.at(x, y).z;
        f.depthM.at(x, y) = std::isfinite(z) && z > 0 ? z : 0.0f;
      }
    pcl::PointCloud<pcl::PointXYZRGBA> rgb;
    rgb.resize(xyz.size());
    rgb.width = xyz.width, rgb.height = xyz.height;
    pcl::io::LZFRGB24ImageReader r24;
    pcl::io::LZFYUV422ImageReader ryuv;
    pcl::io::LZFBayer8ImageReader rbayer;
    if (!r24.read(cpath.string(), rgb) && !ryuv.read(cpath.string(), rgb) &&
        !rbayer.read(cpath.string(), rgb))
      throw DataError(cpath.string() + ": frame " + std::to_string(cursor_) +
                      ": not a readable PCLZF color image");
    if (rgb.width != xyz.width || rgb.height != xyz.height)
      throw DataError(cpath.string() + ": color size differs from depth");
    f.color = Image<Rgb8>(int(rgb.width), int(rgb.height));
    for (int y = 0; y < int(rgb.height); ++y)
      for (int x = 0; x < int(rgb.width); ++x) {
        const auto& p = rgb.at(x, y);
        f.color.at(x, y) = {p.r, p.g, p.b};
      }
  } else {
    const fs::path dpath = folder_ / (stem + "_depth.tiff"), cpath = folder_ / (stem + "_rgb.tiff");
    const cv::Mat d = cv::imread(dpath.string(), cv::IMREAD_UNCHANGED);
    if (d.empty() || d.type() != CV_16UC1)
      throw DataError(dpath.string() + ": frame " + std::to_string(cursor_) +
                      ": not a 16-bit 1-channel TIFF");
    const cv::Mat c = cv::imread(cpath.string(), cv::IMREAD_COLOR);
    if (c.empty() || c.size() != d.size())
      throw DataError(cpath.string() + ": frame " + std::to_string(cursor_) +
                      ": missing, unreadable, or not the depth's size");
    f.depthM = Image<float>(d.cols, d.rows);
    f.color = Image<Rgb8>(d.cols, d.rows);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        f.depthM.at(x, y) = float(double(d.at<std::uint16_t>(y, x)) * 0.001);  // millimetres
        const cv::Vec3b p = c.at<cv::Vec3b>(y, x);
        f.color.at(x, y) = {p[2], p[1], p[0]};
      }
  }
  ++cursor_;
  return f;
}

}  // namespace adhuc::pcd
