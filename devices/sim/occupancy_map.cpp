#include "devices/sim/occupancy_map.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>  // The IMREAD_ flags only: the media plugin reads.
#include <opencv2/imgproc.hpp>

#include "devices/media/media.hpp"

namespace idog::devices::sim {
namespace {

constexpr int kMaxSide = 20000;  // Cells; 1 km at 5 cm.
constexpr std::uintmax_t kMaxYamlBytes = 64 * 1024;

std::string At(const std::string& file, const YAML::Mark& m) {
  // yaml-cpp counts lines from 0; editors from 1.
  return file + ":" + std::to_string(m.line >= 0 ? m.line + 1 : 1) + ": ";
}

}  // namespace

OccupancyGrid::OccupancyGrid(const cv::Mat& solid, double resolution_m, cv::Point2d origin_m)
    : cols_(solid.cols), rows_(solid.rows), res_(resolution_m), origin_(origin_m) {
  cv::Mat flipped;
  cv::flip(solid, flipped, 0);  // Row 0 = the bottom, so that row index grows with y.
  solid_.assign(static_cast<std::size_t>(cols_) * static_cast<std::size_t>(rows_), 0);
  cv::Mat free_mask(rows_, cols_, CV_8UC1);
  for (int r = 0; r < rows_; ++r) {
    const std::uint8_t* in = flipped.ptr<std::uint8_t>(r);
    std::uint8_t* f = free_mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols_; ++c) {
      const bool s = in[c] != 0;
      solid_[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
             static_cast<std::size_t>(c)] = s ? 1 : 0;
      f[c] = s ? 0 : 255;
    }
  }
  cv::distanceTransform(free_mask, coarse_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  // The same cells inside a ring of solid ones, for Cast: a ray from inside meets the ring
  // before it can leave, so that its steps need no bounds test.
  const auto padded_cols = static_cast<std::size_t>(cols_) + 2;
  padded_.assign(padded_cols * (static_cast<std::size_t>(rows_) + 2), 1);
  for (int r = 0; r < rows_; ++r) {
    std::copy_n(solid_.begin() + static_cast<std::ptrdiff_t>(r) * cols_, cols_,
                padded_.begin() + static_cast<std::ptrdiff_t>((r + 1) * padded_cols + 1));
  }
  // The solid cells of that ring and map with a free cell beside them, row by row: the nearest
  // point of the solid cells to a free point lies in one of them (on a face between a solid
  // and a free cell, or at a corner of such a solid cell), so WallDistance looks at no other.
  const auto pitch = static_cast<std::ptrdiff_t>(padded_cols);
  edge_start_.assign(1, 0);
  for (std::ptrdiff_t r = 0; r < rows_ + 2; ++r) {
    for (std::ptrdiff_t c = 0; c < pitch; ++c) {
      const std::ptrdiff_t i = r * pitch + c;
      if (!padded_[i]) continue;
      const bool beside_free = (c > 0 && !padded_[i - 1]) || (c + 1 < pitch && !padded_[i + 1]) ||
                               (r > 0 && !padded_[i - pitch]) ||
                               (r + 1 < rows_ + 2 && !padded_[i + pitch]);
      if (beside_free) edge_x_.push_back(static_cast<int>(c) - 1);
    }
    edge_start_.push_back(edge_x_.size());
  }

  // Wall shading from the smoothed wall direction: the gradient of the blurred solid mask
  // points into the wall; light comes from the south-west, a little from above.
  cv::Mat soft, gx, gy;
  free_mask.convertTo(soft, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(soft, soft, cv::Size(0, 0), 2.0);
  cv::Sobel(soft, gx, CV_32F, 1, 0);
  cv::Sobel(soft, gy, CV_32F, 0, 1);
  shade_.assign(solid_.size(), 150);
  const double light = 1.1;  // Radians from +x.
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * static_cast<std::size_t>(cols_) +
                            static_cast<std::size_t>(c);
      if (!solid_[i]) continue;
      // The free side's direction (toward more free space) is the wall's outward normal.
      const double nx = gx.at<float>(r, c), ny = gy.at<float>(r, c);
      const double n = std::hypot(nx, ny);
      if (n < 1e-6) continue;
      const double a = std::atan2(ny, nx);
      shade_[i] = static_cast<std::uint8_t>(std::lround(158 + 24 * std::cos(a - light)));
    }
  }
}

cv::Point2i OccupancyGrid::CellOf(cv::Point2d p) const {
  const double gx = std::floor((p.x - origin_.x) / res_), gy = std::floor((p.y - origin_.y) / res_);
  auto clampi = [](double v) { return static_cast<int>(std::clamp(v, -1e9, 1e9)); };
  return {clampi(gx), clampi(gy)};
}

bool OccupancyGrid::Solid(cv::Point2i c) const {
  if (c.x < 0 || c.y < 0 || c.x >= cols_ || c.y >= rows_) return true;
  return solid_[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(cols_) +
                static_cast<std::size_t>(c.x)] != 0;
}

std::uint8_t OccupancyGrid::WallShade(cv::Point2i c) const {
  if (c.x < 0 || c.y < 0 || c.x >= cols_ || c.y >= rows_) return 150;
  return shade_[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(cols_) +
                static_cast<std::size_t>(c.x)];
}

double OccupancyGrid::CentreDistance(cv::Point2i c) const {
  if (Solid(c)) return 0;
  return coarse_.at<float>(c.y, c.x) * res_;
}

double OccupancyGrid::WallDistance(cv::Point2d p, double cap_m) const {
  const cv::Point2i c = CellOf(p);
  if (Solid(c)) return 0;
  const double centre_to_centre = coarse_.at<float>(c.y, c.x) * res_;
  // The nearest solid boundary is within half a cell's diagonal of that centre-to-centre
  // distance, less half a cell; beyond the cap a lower bound will do.
  if (centre_to_centre - res_ > cap_m) return centre_to_centre - res_;
  const int reach = static_cast<int>(std::ceil(centre_to_centre / res_)) + 2;
  double best2 = std::numeric_limits<double>::infinity();
  // Every solid cell within reach of c that has a free cell beside it (the ring outside the
  // map included), in rows -1 to rows_.
  const int y_first = std::max(c.y - reach, -1), y_last = std::min(c.y + reach, rows_);
  for (int y = y_first; y <= y_last; ++y) {
    const auto row = static_cast<std::size_t>(y + 1);
    const auto end = edge_x_.begin() + static_cast<std::ptrdiff_t>(edge_start_[row + 1]);
    auto it = std::lower_bound(edge_x_.begin() + static_cast<std::ptrdiff_t>(edge_start_[row]), end,
                               c.x - reach);
    for (; it != end && *it <= c.x + reach; ++it) {
      const int x = *it;
      const double lx = origin_.x + x * res_, ly = origin_.y + y * res_;
      const double dx = std::max({lx - p.x, 0.0, p.x - (lx + res_)});
      const double dy = std::max({ly - p.y, 0.0, p.y - (ly + res_)});
      best2 = std::min(best2, dx * dx + dy * dy);
    }
  }
  return std::sqrt(best2);
}

std::optional<GridHit> OccupancyGrid::Cast(cv::Point2d o, cv::Point2d d, double max_t) const {
  const double gx = (o.x - origin_.x) / res_, gy = (o.y - origin_.y) / res_;
  cv::Point2i cell = CellOf(o);
  if (Solid(cell)) return GridHit{0, cell, false};
  const double dx = d.x / res_, dy = d.y / res_;  // Cells per unit t.
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double next_x =
      std::abs(dx) < 1e-12 ? kInf : (sx > 0 ? cell.x + 1 - gx : gx - cell.x) / std::abs(dx);
  double next_y =
      std::abs(dy) < 1e-12 ? kInf : (sy > 0 ? cell.y + 1 - gy : gy - cell.y) / std::abs(dy);
  const double step_x = std::abs(dx) < 1e-12 ? kInf : 1.0 / std::abs(dx);
  const double step_y = std::abs(dy) < 1e-12 ? kInf : 1.0 / std::abs(dy);
  // The cell as an index into padded_, stepped by one along a row or by a row.
  const std::ptrdiff_t pitch = cols_ + 2;
  std::ptrdiff_t at = (cell.y + 1) * pitch + cell.x + 1;
  const std::ptrdiff_t step_at_x = sx, step_at_y = sy * pitch;
  const std::uint8_t* solid = padded_.data();
  for (;;) {
    double t;
    bool x_face;
    if (next_x < next_y) {
      t = next_x;
      next_x += step_x;
      at += step_at_x;
      x_face = true;
    } else {
      t = next_y;
      next_y += step_y;
      at += step_at_y;
      x_face = false;
    }
    if (t > max_t) return std::nullopt;
    if (solid[at]) {
      return GridHit{
          t, {static_cast<int>(at % pitch) - 1, static_cast<int>(at / pitch) - 1}, x_face};
    }
  }
}

cv::Mat OccupancyGrid::Picture() const {
  cv::Mat img(rows_, cols_, CV_8UC1);
  for (int r = 0; r < rows_; ++r) {
    std::uint8_t* out = img.ptr<std::uint8_t>(rows_ - 1 - r);
    for (int c = 0; c < cols_; ++c) out[c] = Solid({c, r}) ? 90 : 235;
  }
  return img;
}

MapLoad LoadOccupancyMap(const std::string& yaml_path) {
  MapLoad out;
  auto fail = [&](const std::string& msg) {
    out.errors.push_back(msg);
    return out;
  };
  namespace fs = std::filesystem;
  std::error_code ec;
  // A map file is a few lines: anything that is not a file, or is large, is not one (and a
  // device or a pipe named here must not hang the loader).
  if (fs::exists(yaml_path, ec) && !fs::is_regular_file(yaml_path, ec)) {
    return fail(yaml_path + ": not a file; a map is a YAML file naming its image");
  }
  if (fs::is_regular_file(yaml_path, ec) && fs::file_size(yaml_path, ec) > kMaxYamlBytes) {
    return fail(yaml_path + ": " + std::to_string(fs::file_size(yaml_path, ec)) +
                " bytes; a map's YAML file is at most " + std::to_string(kMaxYamlBytes));
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    return fail(yaml_path + ": cannot read the map file");
  } catch (const YAML::Exception& e) {
    return fail(At(yaml_path, e.mark) + "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    return fail(At(yaml_path, root.Mark()) +
                "a map file is a mapping of keys (image, resolution, origin, negate, "
                "occupied_thresh, free_thresh)");
  }
  std::string image;
  double resolution = 0, occupied = 0.65, free_t = 0.196;
  cv::Point2d origin;
  double yaw = 0;
  int negate = 0;
  bool have_image = false, have_res = false, have_origin = false;
  const std::vector<std::string> known = {"image", "resolution",      "origin",     "negate",
                                          "mode",  "occupied_thresh", "free_thresh"};
  for (const auto& kv : root) {
    std::string key;
    try {
      key = kv.first.as<std::string>();
    } catch (const YAML::Exception& e) {
      out.errors.push_back(At(yaml_path, e.mark) + "a key must be a name");
      continue;
    }
    const YAML::Node& v = kv.second;
    const std::string at = At(yaml_path, v.Mark().line >= 0 ? v.Mark() : kv.first.Mark());
    auto number = [&](double& dst, double lo, double hi, const std::string& what) {
      try {
        dst = v.as<double>();
      } catch (const YAML::Exception&) {
        out.errors.push_back(at + "'" + key + "' must be a number (" + what + ")");
        return false;
      }
      if (!(dst >= lo && dst <= hi)) {
        out.errors.push_back(at + "'" + key + "' must be " + what);
        return false;
      }
      return true;
    };
    if (key == "image") {
      if (!v.IsScalar() || v.as<std::string>().empty()) {
        out.errors.push_back(at + "'image' must name the map's image file (PGM or PNG)");
      } else {
        image = v.as<std::string>();
        have_image = true;
      }
    } else if (key == "resolution") {
      have_res = number(resolution, 0.005, 1.0, "metres a cell, 0.005 to 1");
    } else if (key == "occupied_thresh") {
      number(occupied, 0, 1, "a probability, 0 to 1");
    } else if (key == "free_thresh") {
      number(free_t, 0, 1, "a probability, 0 to 1");
    } else if (key == "negate") {
      double n = 0;
      if (number(n, 0, 1, "0 or 1") && n != 0 && n != 1) {
        out.errors.push_back(at + "'negate' must be 0 or 1");
      }
      negate = n == 1 ? 1 : 0;
    } else if (key == "mode") {
      const std::string m = v.IsScalar() ? v.as<std::string>() : "";
      if (m != "trinary" && m != "scale") {
        out.errors.push_back(at +
                             "'mode' must be \"trinary\" or \"scale\" (a \"raw\" map is not a "
                             "floor plan)");
      }
    } else if (key == "origin") {
      if (!v.IsSequence() || v.size() != 3) {
        out.errors.push_back(at +
                             "'origin' must be [x, y, yaw]: the image's lower-left corner in "
                             "metres and its rotation in radians");
        continue;
      }
      double xyz[3] = {0, 0, 0};
      bool ok = true;
      for (std::size_t i = 0; i < 3; ++i) {
        try {
          xyz[i] = v[i].as<double>();
          ok = ok && std::isfinite(xyz[i]) && std::abs(xyz[i]) < 1e6;
        } catch (const YAML::Exception&) {
          ok = false;
        }
      }
      if (!ok) {
        out.errors.push_back(at + "'origin' must be three numbers [x, y, yaw] (metres, radians)");
        continue;
      }
      origin = {xyz[0], xyz[1]};
      yaw = xyz[2];
      have_origin = true;
      if (std::abs(yaw) > 1e-9) {
        out.errors.push_back(at +
                             "'origin' yaw must be 0: a rotated map is not supported (rotate "
                             "the image instead)");
      }
    } else {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      out.errors.push_back(at + "unknown key '" + key + "' (known: " + list + ")");
    }
  }
  const std::string top = yaml_path + ":1: ";
  if (!have_image) out.errors.push_back(top + "'image' is required");
  if (!have_res) {
    if (!root["resolution"]) out.errors.push_back(top + "'resolution' is required");
  }
  if (!have_origin && !root["origin"]) out.errors.push_back(top + "'origin' is required");
  if (free_t >= occupied) {
    out.errors.push_back(top + "free_thresh must be below occupied_thresh");
  }
  if (!out.errors.empty()) return out;

  fs::path img_path(image);
  if (img_path.is_relative()) img_path = fs::path(yaml_path).parent_path() / img_path;
  if (!fs::is_regular_file(img_path, ec)) {
    return fail(At(yaml_path, root["image"].Mark()) + "the map image '" + img_path.string() +
                "' does not exist or is not a file");
  }
  std::string why;
  const cv::Mat gray = media::ReadImage(img_path.string(), cv::IMREAD_GRAYSCALE, &why);
  if (!why.empty()) return fail(why);
  if (gray.empty()) {
    return fail(At(yaml_path, root["image"].Mark()) + "cannot read '" + img_path.string() +
                "' as an image (PGM or PNG)");
  }
  if (gray.cols > kMaxSide || gray.rows > kMaxSide) {
    return fail(At(yaml_path, root["image"].Mark()) + "the map image is " +
                std::to_string(gray.cols) + " x " + std::to_string(gray.rows) + " cells; at most " +
                std::to_string(kMaxSide) + " a side");
  }
  // map_server's reading of a pixel: occupancy p = (255 - v) / 255 (v / 255 negated); free
  // below free_thresh, occupied above occupied_thresh, unknown between. Only free is floor.
  cv::Mat solid(gray.size(), CV_8UC1);
  out.free_mask.create(gray.size(), CV_8UC1);
  out.occupied_mask.create(gray.size(), CV_8UC1);
  std::size_t free_cells = 0;
  for (int r = 0; r < gray.rows; ++r) {
    const std::uint8_t* in = gray.ptr<std::uint8_t>(r);
    std::uint8_t* s = solid.ptr<std::uint8_t>(r);
    std::uint8_t* f = out.free_mask.ptr<std::uint8_t>(r);
    std::uint8_t* o = out.occupied_mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < gray.cols; ++c) {
      const double p = negate ? in[c] / 255.0 : (255 - in[c]) / 255.0;
      const bool is_free = p < free_t;
      s[c] = is_free ? 0 : 1;
      f[c] = is_free ? 255 : 0;
      o[c] = p > occupied ? 255 : 0;
      free_cells += is_free ? 1 : 0;
    }
  }
  if (free_cells == 0) return fail(top + "the map has no free cell: nowhere to walk");
  out.map = std::make_shared<OccupancyGrid>(solid, resolution, origin);
  out.resolution_m = resolution;
  out.origin_m = origin;
  return out;
}

}  // namespace idog::devices::sim
