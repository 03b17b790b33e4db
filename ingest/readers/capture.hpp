// Helpers shared by the capture readers (grid, Stanford, rig): the geometry of a camera grid on
// z = 0, and typed reads of hand-written JSON whose errors name the file and the field.
#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lf/lightfield.hpp"
#include "lf/readers.hpp"

namespace lf::detail {

// A number for a message: 9 significant digits, no trailing zeros ("0.025", "1e-05").
std::string number_text(double v);

// Every ingest's first check: an existing `out` (anything at that path) is an lf::Error
// "OUT exists; --force replaces it" unless `force`.
void refuse_existing_output(const std::filesystem::path& out, bool force);

// A warning: appended to options.warnings when set, else printed to stderr as "warning: TEXT".
void warn(const IngestOptions& options, const std::string& text);

// How provenance records an input path: as the user gave it (relative stays relative),
// lexically normal, without a trailing separator.
std::string source_path(const std::filesystem::path& path);

// "a, b, c" for up to `max` names, then ", ... and N more".
std::string list_names(const std::vector<std::string>& names, size_t max = 12);

// Camera positions of a rows x cols grid, row-major, in metres on z = 0 (x right, y up).
using GridPositions = std::vector<std::array<double, 2>>;

struct StPlane {
  double depth = 1.0;       // the ST plane is z = -depth
  double half_width = 0.5;  // centred on the z axis
  double half_height = 0.5;
};

// The light field geometry of a camera grid: the rectilinear grid the model needs is made by
// giving every column the mean x of its cameras and every row the mean y (a camera further than a
// quarter of a cell from its column or row is an error, naming `where` and the view). x must
// increase with col and y decrease with row. The UV rectangle is the cameras' bounding box grown
// by half a cell on every side (half of `fallback_spacing` along an axis with one camera).
LightFieldInfo grid_geometry(int rows, int cols, const GridPositions& positions,
                             double fallback_spacing, const StPlane& st, int width, int height,
                             const std::string& where);

// What is wrong with `file` when it is a symbolic link that leads nowhere: "a symbolic link to
// T, which does not exist" or "a loop of symbolic links"; "" otherwise.
std::string broken_link(const std::filesystem::path& file);

// Reads one view, premultiplied linear. With a non-empty `matte_file` the colour is read as
// opaque and its alpha is the matte's red channel read linearly (coverage 0..1).
Image read_view(const std::filesystem::path& file, const ReadOptions& read,
                const std::filesystem::path& matte_file);

// Reads the views of an already-rectified capture from `files` (row-major, one per view of
// `info`) and writes `out` atomically with them. Every file is checked to exist before any is
// decoded; the first view sets the view size (info.width/height) and every other must match
// (the error names both files). With a non-empty `alpha_dir`, each view's alpha is the red
// channel, read linearly, of the matte of the same file name in that folder, and its colour is
// read as opaque and premultiplied by it. Returns the written manifest.
LightFieldInfo write_capture(const std::filesystem::path& out, LightFieldInfo info,
                             const std::vector<std::filesystem::path>& files,
                             const ReadOptions& read, const std::filesystem::path& alpha_dir,
                             bool quiet);

// The provenance.matting object for views that `lfedit matte` wrote: when `folder` holds a
// matte.json of format "lfedit-matte", its method, parameters and bit depth with the summed
// counts of its images (JSON text); else "". A matte.json that is not valid JSON, or not an
// object, is an lf::Error naming it.
std::string matting_provenance(const std::filesystem::path& folder);

// Typed fields of a hand-written JSON file; every error is "FILE: field.path: what".
class JsonFields {
 public:
  using json = nlohmann::json;
  explicit JsonFields(std::filesystem::path file) : file_(std::move(file)) {}

  // Parses the file; a syntax error names the byte and what nlohmann found.
  json parse() const;
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;

  static std::string join(const std::string& parent, const std::string& key);
  static std::string found(const json& j);

  bool has(const json& obj, const char* key) const { return obj.contains(key); }
  const json& field(const json& obj, const std::string& parent, const char* key) const;
  const json& object(const json& obj, const std::string& parent, const char* key) const;
  const json& array(const json& obj, const std::string& parent, const char* key) const;
  int integer(const json& j, const std::string& path, int min_value) const;
  double number(const json& j, const std::string& path) const;
  double positive(const json& j, const std::string& path) const;
  std::string string(const json& j, const std::string& path) const;
  // An array of exactly n numbers.
  std::vector<double> numbers(const json& j, const std::string& path, size_t n) const;
  ColorSpace color_space(const json& j, const std::string& path) const;
  AlphaMode alpha(const json& j, const std::string& path) const;

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

}  // namespace lf::detail
