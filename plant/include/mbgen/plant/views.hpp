// Pictures of a MuJoCo run the way the original work shows its organisms (docs/plant.md): a top
// view of the module boxes at several times with the path of the base, and a side view for
// legged organisms. gnuplot PNGs, no OpenGL.
#pragma once

#include "mbgen/plant/mujoco_plant.hpp"
#include "mbgen/support/output_files.hpp"

#include <string>
#include <vector>

namespace mbgen::plant {

/// The gnuplot script of the top view (`side` false: the ground plane seen from above) or the
/// side view (`side` true: world x against height), drawing into `png_path`.
std::string view_script(const MujocoPlant& plant, bool side, const std::string& png_path,
                        const std::string& title);

/// The names of the pictures beside a run's --plot PNG: run.png gives run_top.png, run_side.png.
std::string view_path(const std::string& plot_path, const std::string& view);

/// Renders the top view, and the side view when `side`, beside `plot_path`, as files of
/// `output` (staged: they appear with the run's other outputs at its commit, or not at all).
/// Returns their paths. Throws std::runtime_error as sim::render_gnuplot does, naming the
/// targets, never a staged name.
std::vector<std::string> render_views(const MujocoPlant& plant, const std::string& plot_path,
                                      const std::string& title, bool side,
                                      OutputTransaction& output);

}  // namespace mbgen::plant
