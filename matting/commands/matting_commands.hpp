// `lfedit matte`: folders of camera images and clean plates -> folders of mattes (RGBA PNG,
// straight alpha, the recovered foreground colour). For the program's table, the demo and the
// tests; not part of the public API.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "lf/matting.hpp"

namespace lf {

enum class MatteMethod { Bayes, Triangulation, Difference };

struct MatteJob {
  // One folder each for bayes and difference; two each for triangulation (the same object over
  // the first and the second plates, images paired across the folders by name).
  std::vector<std::filesystem::path> image_dirs;
  std::vector<std::filesystem::path> plate_dirs;
  std::filesystem::path out_dir;
  MatteMethod method = MatteMethod::Bayes;
  std::optional<std::filesystem::path> trimap_dir;  // bayes only
  matting::BayesOptions bayes;
  // bayes: the images are the views of a rectified camera array described by this grid
  // manifest (lfedit-grid; views matched to images by file name without extension), each with
  // its own plate: the other views' evidence decides what one image cannot (array_evidence).
  std::optional<std::filesystem::path> array;
  matting::ArrayOptions array_options;
  matting::DifferenceOptions difference;
  int bits = 0;  // PNG sample depth, 8 or 16; 0: 16 when an input is deeper than 8 bits
  bool quiet = false;
  // Replace an existing MATTES_DIR that holds files (mattes a user may have touched up are
  // refused without it).
  bool force = false;
};

struct MatteJobImage {
  std::string name;  // the output file name, NAME.png
  int width = 0;
  int height = 0;
  matting::MatteStats stats;
  matting::ArrayViewCounts array;  // with --array
};

struct MatteJobReport {
  std::vector<MatteJobImage> images;
  // With --array: the depth range swept and whether it was estimated, and the evidence's time.
  bool array = false;
  double array_near = 0.0, array_far = 0.0;
  bool array_estimated = false;
  double array_seconds = 0.0;
  int bits = 8;
  double seconds = 0.0;
};

// Pairs every image with its plate (and trimap) by file name without extension, checks every
// pair's sizes from the file headers, then mattes all images (in parallel) into a staging folder
// and moves the results into out_dir only when every one succeeded: an error (a missing plate,
// sizes that differ, an unreadable file) names the image and leaves out_dir as it was.
// Also writes out_dir/matte.json: the method, its parameters and each image's summary.
MatteJobReport run_matte_job(const MatteJob& job);

// The summary table printed by `lfedit matte`.
std::string matte_report_table(const MatteJobReport& report);

std::vector<Command> matting_commands();

}  // namespace lf
