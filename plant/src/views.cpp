// The top and side views of a MuJoCo run (views.hpp, docs/plant.md).
#include "mbgen/plant/views.hpp"

#include "mbgen/simulation/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace mbgen::plant {

namespace {

using Point = Eigen::Vector2d;

// Andrew's monotone chain: the convex hull of a few points, counter-clockwise.
std::vector<Point> convex_hull(std::vector<Point> p) {
  std::sort(p.begin(), p.end(), [](const Point& a, const Point& b) {
    return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y();
  });
  auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Point> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

// A box's outline in the view: its 8 corners projected, then their hull.
std::vector<Point> outline(const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
                           const Eigen::Vector3d& size, bool side) {
  std::vector<Point> corners;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d local(((c & 1) ? 0.5 : -0.5) * size.x(),
                                ((c & 2) ? 0.5 : -0.5) * size.y(),
                                ((c & 4) ? 0.5 : -0.5) * size.z());
    const Eigen::Vector3d p = centre + axes * local;
    corners.emplace_back(p.x(), side ? p.z() : p.y());
  }
  return convex_hull(corners);
}

// From light (early) to dark (late) blue.
std::string colour(std::size_t k, std::size_t count) {
  const double f = count > 1 ? static_cast<double>(k) / static_cast<double>(count - 1) : 1.0;
  const auto mix = [f](int light, int dark) {
    return static_cast<int>(std::lround(light + f * (dark - light)));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", mix(0x9e, 0x08), mix(0xca, 0x30), mix(0xe1, 0x6b));
}

std::string datablocks(const MujocoPlant& plant, bool side) {
  std::string s;
  const auto& snapshots = plant.snapshots();
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const Snapshot& snap = snapshots[k];
    s += fmt::format("$s{} << EOD\n", k);
    for (std::size_t b = 0; b < snap.centre.size(); ++b) {
      const std::vector<Point> hull = outline(snap.centre[b], snap.axes[b], snap.size[b], side);
      for (const Point& p : hull) s += fmt::format("{:.6g} {:.6g}\n", p.x(), p.y());
      if (!hull.empty()) s += fmt::format("{:.6g} {:.6g}\n\n", hull[0].x(), hull[0].y());
    }
    s += "EOD\n";
  }
  s += "$path << EOD\n";
  if (!side) {
    for (const Eigen::Vector3d& p : plant.base().path) s += fmt::format("{:.6g} {:.6g}\n", p(1), p(2));
  }
  s += "EOD\n";
  return s;
}

}  // namespace

std::string view_script(const MujocoPlant& plant, bool side, const std::string& png_path,
                        const std::string& title) {
  std::string s = "set terminal pngcairo size 1100,700 font 'Sans,10'\n";
  s += fmt::format("set output {}\n", sim::gnuplot_quote(png_path));
  s += fmt::format("set title {} noenhanced\n", sim::gnuplot_quote(title));
  s += "set size ratio -1\nset grid\nset key outside right top noenhanced\n";
  s += side ? "set xlabel 'x [m]'\nset ylabel 'height [m]'\n"
            : "set xlabel 'x [m]'\nset ylabel 'y [m]'\n";
  s += datablocks(plant, side);
  if (side) s += "set arrow from graph 0, first 0 to graph 1, first 0 nohead lw 2 lc rgb '#7f7f7f'\n";
  s += "plot ";
  const auto& snapshots = plant.snapshots();
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    const std::string c = colour(k, snapshots.size());
    s += fmt::format("$s{} with filledcurves closed fc rgb '{}' fs transparent solid 0.35 "
                     "border lc rgb '{}' title 't = {:.3g} s', ",
                     k, c, c, snapshots[k].t);
  }
  s += side ? "NaN notitle\n" : "$path with lines lw 2.5 lc rgb '#d62728' title 'base path'\n";
  return s;
}

std::string view_path(const std::string& plot_path, const std::string& view) {
  const std::string suffix = ".png";
  const bool png = plot_path.size() >= suffix.size() &&
                   plot_path.compare(plot_path.size() - suffix.size(), suffix.size(), suffix) == 0;
  const std::string stem = png ? plot_path.substr(0, plot_path.size() - suffix.size()) : plot_path;
  return stem + "_" + view + ".png";
}

std::vector<std::string> render_views(const MujocoPlant& plant, const std::string& plot_path,
                                      const std::string& title, bool side,
                                      OutputTransaction& output) {
  std::vector<std::string> written;
  for (bool s : {false, true}) {
    if (s && !side) continue;
    const std::string path = view_path(plot_path, s ? "side" : "top");
    const std::string staged = output.stage_path(path);
    try {
      sim::render_gnuplot(
          [&](const std::string& png) {
            return view_script(plant, s, png, title + (s ? ": side view" : ": top view"));
          },
          staged);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(output.with_target_names(e.what()));
    }
    written.push_back(path);
  }
  return written;
}

}  // namespace mbgen::plant
