#include "nav_core/vision/vp_overlay.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

#include "nav_core/vision/vp_stages.hpp"

namespace idog::nav {
namespace {

const cv::Scalar kEdge(255, 255, 0);        // Cyan.
const cv::Scalar kRejected(90, 90, 90);     // Grey.
const cv::Scalar kKept(0, 140, 255);        // Orange.
const cv::Scalar kInlier(0, 220, 0);        // Green.
const cv::Scalar kFrameVp(255, 80, 0);      // Blue.
const cv::Scalar kLeastSquares(0, 0, 255);  // Red.
const cv::Scalar kBuffered(0, 255, 255);    // Yellow.
const cv::Scalar kBand(200, 200, 200);
constexpr int kStrip = 40;

cv::Point Px(cv::Point2d p) {
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

}  // namespace

cv::Mat DrawVpOverlay(const cv::Mat& image, const VpReport& report) {
  std::string ignored;
  cv::Mat gray = image.empty() ? cv::Mat() : ToGray8(image, &ignored);
  const int w = std::max(gray.empty() ? 320 : gray.cols, 320);
  const int h = gray.empty() ? 240 : gray.rows;
  cv::Mat out(h + kStrip, w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat body = out(cv::Rect(0, 0, w, h));
  if (!gray.empty()) {
    // A darkened copy of the frame, so that the drawing stands out.
    cv::Mat bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    bgr.convertTo(body(cv::Rect(0, 0, gray.cols, gray.rows)), CV_8UC3, 0.55);
  }
  if (!report.edges.empty() && !gray.empty()) {
    cv::Mat edges;
    const double s = report.edges_scale > 0 ? report.edges_scale : 1.0;
    cv::resize(report.edges, edges, cv::Size(), 1.0 / s, 1.0 / s, cv::INTER_NEAREST);
    // Outdoor reports hold only the lower half's edges.
    const int top = gray.rows - edges.rows;
    if (top >= 0 && edges.cols <= gray.cols) {
      body(cv::Rect(0, top, edges.cols, edges.rows)).setTo(kEdge * 0.6, edges);
    }
  }
  const int thick = std::max(1, w / 640);
  if (report.candidate_region.area() > 0) {
    cv::rectangle(body, Px(report.candidate_region.tl()), Px(report.candidate_region.br()), kBand,
                  1, cv::LINE_AA);
  }
  for (const ImageLine& l : report.lines) {
    const cv::Scalar c = l.inlier ? kInlier : (l.use == LineUse::kKept ? kKept : kRejected);
    cv::line(body, Px(l.p0), Px(l.p1), c, l.inlier ? 2 * thick : thick, cv::LINE_AA);
  }
  const int r = 6 * thick;
  // The principal point, under the vanishing points.
  cv::drawMarker(body, Px(report.principal_point), kBand, cv::MARKER_TILTED_CROSS, 2 * r, 1);
  if (report.vp_frame)
    cv::circle(body, Px(*report.vp_frame), r + 3, kFrameVp, 2 * thick, cv::LINE_AA);
  if (report.vp_least_squares)
    cv::circle(body, Px(*report.vp_least_squares), r - 2, kLeastSquares, cv::FILLED, cv::LINE_AA);
  if (report.vp_buffered) {
    cv::drawMarker(body, Px(*report.vp_buffered), kBuffered, cv::MARKER_CROSS, 4 * r, 2 * thick,
                   cv::LINE_AA);
  }

  // The deviation bar: 0 at the left end, 255 at the right, the principal point in the middle.
  cv::Mat strip = out(cv::Rect(0, h, w, kStrip));
  strip.setTo(cv::Scalar(30, 30, 30));
  const int bar_x0 = 10, bar_x1 = w - 10, bar_y = 12;
  cv::line(strip, {bar_x0, bar_y}, {bar_x1, bar_y}, kBand, 1);
  cv::line(strip, {(bar_x0 + bar_x1) / 2, bar_y - 6}, {(bar_x0 + bar_x1) / 2, bar_y + 6}, kBand, 1);
  char text[160];
  if (report.deviation) {
    const int x = bar_x0 + (bar_x1 - bar_x0) * *report.deviation / 255;
    cv::rectangle(strip, cv::Point(x - 3, bar_y - 7), cv::Point(x + 3, bar_y + 7), kBuffered,
                  cv::FILLED);
    std::snprintf(text, sizeof text, "deviation %d  inliers %d/%d  conf %.2f", *report.deviation,
                  report.inliers, report.lines_kept, report.confidence);
  } else {
    std::snprintf(text, sizeof text, "no vanishing point: %s", report.reason.c_str());
  }
  cv::putText(strip, text, {bar_x0, 34}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
  // Legend, right-aligned in the strip.
  struct Item {
    const char* name;
    cv::Scalar color;
  };
  const Item items[] = {{"inlier", kInlier}, {"kept", kKept},       {"rejected", kRejected},
                        {"frame", kFrameVp}, {"LS", kLeastSquares}, {"buffered", kBuffered}};
  int lx = w - 10;
  for (int i = static_cast<int>(std::size(items)) - 1; i >= 0; --i) {
    int base = 0;
    const cv::Size ts = cv::getTextSize(items[i].name, cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base);
    lx -= ts.width;
    if (lx < w / 2) break;
    cv::putText(strip, items[i].name, {lx, 34}, cv::FONT_HERSHEY_SIMPLEX, 0.38, items[i].color, 1,
                cv::LINE_AA);
    lx -= 8;
  }
  return out;
}

}  // namespace idog::nav
