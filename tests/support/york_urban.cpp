#include "tests/support/york_urban.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace idog::testing {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    cell.erase(std::remove(cell.begin(), cell.end(), '\r'), cell.end());
    out.push_back(cell);
  }
  return out;
}

}  // namespace

std::vector<YorkUrbanImage> LoadYorkUrban(const std::string& dir, std::string* error) {
  std::ifstream in(dir + "/gt.csv");
  if (!in) {
    if (error) *error = "cannot open " + dir + "/gt.csv";
    return {};
  }
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = SplitCsv(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* needed : {"image", "focal_px", "pp_x", "pp_y", "forward_vp", "forward_x",
                             "forward_y", "forward_in_image"}) {
    if (!col.count(needed)) {
      if (error) *error = std::string("gt.csv has no column ") + needed;
      return {};
    }
  }
  std::vector<YorkUrbanImage> images;
  while (std::getline(in, line)) {
    const std::vector<std::string> c = SplitCsv(line);
    if (c.size() < header.size()) continue;
    YorkUrbanImage im;
    im.name = c[col["image"]];
    im.path = dir + "/" + im.name;
    im.focal_px = std::stod(c[col["focal_px"]]);
    im.principal_point = {std::stod(c[col["pp_x"]]), std::stod(c[col["pp_y"]])};
    const std::string k = c[col["forward_vp"]];
    im.forward_direction = {std::stod(c[col["vp" + k + "_dx"]]),
                            std::stod(c[col["vp" + k + "_dy"]]),
                            std::stod(c[col["vp" + k + "_dz"]])};
    im.forward_px = {std::stod(c[col["forward_x"]]), std::stod(c[col["forward_y"]])};
    im.forward_in_image = c[col["forward_in_image"]] == "1";
    images.push_back(im);
  }
  if (images.empty() && error) *error = dir + "/gt.csv has no rows";
  return images;
}

double ForwardErrorDeg(const YorkUrbanImage& image, const std::optional<cv::Point2d>& vp) {
  if (!vp) return 90.0;
  cv::Point3d d((vp->x - image.principal_point.x) / image.focal_px,
                (vp->y - image.principal_point.y) / image.focal_px, 1.0);
  const cv::Point3d& g = image.forward_direction;
  const double c = std::abs(d.dot(g)) / (std::sqrt(d.dot(d)) * std::sqrt(g.dot(g)));
  return std::acos(std::min(1.0, c)) * 180.0 / 3.14159265358979323846;
}

double PercentWithin(const std::vector<double>& errors_deg, double deg) {
  if (errors_deg.empty()) return 0.0;
  const auto n =
      std::count_if(errors_deg.begin(), errors_deg.end(), [deg](double e) { return e <= deg; });
  return 100.0 * static_cast<double>(n) / static_cast<double>(errors_deg.size());
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

}  // namespace idog::testing
