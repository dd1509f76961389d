#include "adhuc/sources/pcd_sequence.hpp"

#include <pcl/console/print.h>
#include <pcl/io/lzf_image_io.h>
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

}  // namespace

CloudFrame readOrganizedPcd(const fs::path& file) {
  const std::string where = file.string();
  const PcdCloud cloud = readPcdCloud(file);
  if (cloud.height <= 1)
    throw DataError(where + ": not organized (height " + std::to_string(cloud.height) +
                    "); a frame needs an organized cloud, e.g. 640x480");
  const bool color = !cloud.color.empty();
  CloudFrame out;
  RgbdFrame& f = out.frame;
  const int w = cloud.width, h = cloud.height;
  f.depthM = Image<float>(w, h);
  if (color) f.color = Image<Rgb8>(w, h);
  std::vector<double> rx, px, ry, py;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      const float X = cloud.x[i], Y = cloud.y[i], Z = cloud.z[i];
      if (color) f.color.at(x, y) = cloud.color[i];
      if (!std::isfinite(X) || !std::isfinite(Y) || !std::isfinite(Z) || Z <= 0) continue;
      f.depthM.at(x, y) = Z;
      ++out.finitePoints;
      rx.push_back(double(X) / Z), px.push_back(x);
      ry.push_back(double(Y) / Z), py.push_back(y);
    }
  CameraIntrinsics cam;
  cam.width = w;
  cam.height = h;
  if (out.finitePoints < 100)
    throw DataError(where + ": " + std::to_string(out.finitePoints) +
                    " finite points with z > 0; recovering the camera intrinsics needs at "
                    "least 100");
  const bool xFits = fitAxis(rx, px, cam.fx, cam.cx),
             yFits = xFits && fitAxis(ry, py, cam.fy, cam.cy);
  if (!xFits || !yFits)
    throw DataError(where + ": its " + std::to_string(out.finitePoints) +
                    " finite points do not fit a pinhole camera along " + (xFits ? "y" : "x") +
                    " (pixel = f * " + (xFits ? "Y" : "X") +
                    " / Z + c with f > 0): the camera intrinsics cannot be recovered; an "
                    "organized cloud from a depth camera is needed");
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
