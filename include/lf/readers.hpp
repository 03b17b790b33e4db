// Capture readers: turn a capture on disk into a NAME.lf/ light field.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lf/camera.hpp"
#include "lf/lightfield.hpp"

namespace lf {

struct HciParameters {
  double focal_length_mm = 0.0;
  double sensor_size_mm = 0.0;
  int width = 0;
  int height = 0;
  int cams_x = 0;
  int cams_y = 0;
  double baseline_mm = 0.0;
  double focus_distance_m = 0.0;
};

// Parses an HCI benchmark parameters.cfg; errors name the file, line and key (all the missing
// keys in one error).
HciParameters read_hci_parameters(const std::filesystem::path& cfg);

// The geometry of an HCI scene (the benchmark's parameters.cfg): camera (row, col) at
// x = (col - (nx-1)/2) * b, y = ((ny-1)/2 - row) * b, z = 0; the ST plane at z = -focus
// distance, half extents focus * sensor/2 / focal (sensor_size is the larger side), the same for
// every view. The UV rectangle is the cameras' bounding box grown by half a baseline.
LightFieldInfo hci_geometry(const HciParameters& p);

struct IngestOptions {
  bool quiet = false;  // no progress output
  // Optional folder of mattes: for each view file, a grey image of the same file name whose
  // value (red channel, read linearly, 0..1) is the view's alpha; the view's colour is then read
  // as opaque and premultiplied by it. Empty: alpha comes from the view files themselves.
  std::filesystem::path alpha_dir;
  // Files beside the capture that its metadata does not name (grid: image files in the views'
  // folder the manifest does not name; HCI: input_CamNNN.png beyond the
  // grid; Stanford: image files not named out_RR_CC_Y_X_) are an error listing them; with
  // allow_extra a warning naming them, and they are left out. (Rig: always a warning.)
  bool allow_extra = false;
  // An existing output folder is an error ("OUT.lf exists; --force replaces it"); with force
  // it is replaced atomically once the new light field is complete.
  bool force = false;
  // Where warnings go: appended here when set, else printed to stderr as "warning: ...".
  std::vector<std::string>* warnings = nullptr;
};

// What `lfedit ingest hci` may take from the command line instead of (or over) parameters.cfg:
// --focal-mm, --sensor-mm, --baseline-mm, --focus-m, --grid ROWSxCOLS. Unset: from the file.
struct HciOverrides {
  std::optional<double> focal_length_mm;
  std::optional<double> sensor_size_mm;
  std::optional<double> baseline_mm;
  std::optional<double> focus_distance_m;
  int rows = 0;  // num_cams_y; 0: from parameters.cfg, else from the view count if square
  int cols = 0;  // num_cams_x
};

// `lfedit ingest hci DIR -o OUT.lf`: reads DIR/parameters.cfg (optional when `overrides` give
// focal_length_mm, sensor_size_mm, baseline_mm and focus_distance_m) and DIR/input_CamNNN.png
// (NNN = row * nx + col from the top left). The image size, when the file does not give it,
// is input_Cam000.png's; the grid, when neither the file nor `overrides` give it, a square
// one from the view count. Keys that are needed and given nowhere are one lf::Error naming
// all of them and the flags that give them. Before any view is decoded the input_CamNNN.png
// files are compared with the grid: missing ones are an error listing them, ones beyond it an
// error listing them (with allow_extra a warning; the first rows*cols are ingested), a view of
// another size an error naming it. Writes OUT.lf atomically. Returns the written manifest.
LightFieldInfo ingest_hci(const std::filesystem::path& dir, const std::filesystem::path& out,
                          const IngestOptions& options = {}, const HciOverrides& overrides = {});

// ---------------------------------------------------------------------------------------------
// `lfedit ingest grid MANIFEST.json -o OUT.lf [--alpha DIR] [--allow-extra]`: an
// already-rectified grid of views described by a hand-written capture manifest. Every view covers
// the same ST rectangle. Schema (JSON object; fields required unless marked optional; unknown
// fields are ignored):
//   {
//     "format": "lfedit-grid",                      // optional; when present, exactly this
//     "folder": "views",        // optional: where the names below are, relative to the manifest
//     "images": "img_{row:02}_{col:02}.png",        // the views' names: a pattern, or instead
//     "files": ["a.png", "b.png", ...],             //   rows*cols names, row-major, or instead
//     "match": "cam_(?<row>\\d+)_(?<col>\\d+)\\.png",  //   a regular expression (below)
//     "grid": {"rows": 4, "cols": 4},  // optional with "match" (it follows from the names)
//     "spacing": 0.05,          // metres between neighbouring cameras, or [x, y]; or instead:
//     "positions": [[x, y], ...],  // rows*cols camera positions, row-major (in "units", "axes")
//     "units": 0.001,           // optional: metres per unit of a position; default 1
//     "axes": {"x": "right", "y": "down"},  // optional: which way a position's numbers grow;
//                               //   x "right" | "left", y "up" | "down"; default right, up
//     "st": {"depth": 1.0,      // the ST plane is z = -depth (metres, > 0)
//            "half_width": 0.5, // half extents in metres; or "fov_deg": the full horizontal
//            "half_height": 0.5 // field of view (half_width = depth * tan(fov/2)); optional:
//           },                  //   half_width * view height / view width (square texels)
//     "color_space": "srgb",    // optional: "srgb" | "linear"; default by file extension
//     "alpha": "opaque"         // optional: "opaque" | "straight" | "premultiplied" (how the
//   }                           //   files hold alpha; default "opaque"; --alpha DIR overrides)
// Exactly one of "images", "files" and "match" names the views.
// The image pattern's fields are {row}, {col} and {index} (= row * cols + col), each with an
// optional offset ({row+1}, {col-1}; a negative result is an error) and zero padding
// ({row+1:02}, width 1 to 9); other braces are an error. With "images" or "files", the image
// files (png, jpg, jpeg, exr, hdr, tif, tiff, bmp, tga, webp) in the views' folders that the
// manifest does not name are an error listing them (with allow_extra, a warning naming them),
// and the named files that are missing an error listing them with their (row, col).
// "match" is an ECMAScript regular expression matched against the whole file name of every
// file in the folder; the groups (?<row>...) and (?<col>...) are required, (?<x>...) and
// (?<y>...) (a camera position, together) optional; other group names are an error. Files
// that do not match are listed on stderr as ignored. Row and col numbers may start anywhere:
// their distinct values, sorted, are the grid's rows and cols (row 0 the top), "grid" is then
// checked against them; two files of one (row, col) and cells without a file are errors naming
// them. With positions in the names, the positions decide the placement ("spacing" only gives
// the missing axis's cell of a one-row or one-column grid; "positions" is ignored, with a
// warning): cols by x, rows by y falling, after "units" and "axes"; where that differs from
// the numbers' order (numbers running the other way, lawnmower rows) a warning says so, and
// positions that do not form a grid are an error naming the files.
// Cameras sit on z = 0, x to the right, y up, row 0 the top row: with "spacing" camera (row,
// col) is at x = (col - (cols-1)/2) * sx, y = ((rows-1)/2 - row) * sy, as in the HCI and
// synthetic captures. Positions are snapped to a rectilinear grid (column mean x, row mean y;
// more than a quarter cell off is an error). provenance.axes records how x and y were read.
// Every error names the manifest file and the JSON field. Warnings go to stderr and `report`.
struct GridReport {
  std::vector<std::filesystem::path> files;    // the view files, row-major
  std::vector<std::filesystem::path> extra;    // image files left out (allow_extra)
  std::vector<std::filesystem::path> ignored;  // "match": files of the folder that do not match
  std::vector<std::string> warnings;           // each also printed on stderr
  std::string axes;                            // as provenance.axes
};
LightFieldInfo ingest_grid(const std::filesystem::path& manifest, const std::filesystem::path& out,
                           const IngestOptions& options = {}, GridReport* report = nullptr);

// What a grid manifest describes without reading its views: the geometry (grid, camera
// positions, UV and ST rectangles) for views of width x height, and the file each view is
// named by (row-major; for "images" and "files" they need not exist yet: `lfedit matte
// --array` reads the layout of a manifest that names the mattes it is about to write). The
// manifest's errors as for ingest_grid.
struct GridLayout {
  LightFieldInfo info;
  std::vector<std::filesystem::path> files;
};
GridLayout read_grid_layout(const std::filesystem::path& manifest, int width, int height);

// The image file name a grid pattern gives view (row, col) of a grid with `cols` columns;
// errors name `where` (the manifest and field).
std::string expand_grid_pattern(const std::string& pattern, int row, int col, int cols,
                                const std::string& where);

// `lfedit ingest stanford DIR -o OUT.lf`: the Stanford (New) Light Field Archive layout, files
// out_RR_CC_Y_X_.png (or .jpg/.jpeg), Y and X the gantry's camera position in `units`. Rows are
// the RR indices in order (row 0 first). Columns are placed by X, not by CC, so lawnmower-ordered
// rows (CC running backwards on alternate rows) come out right: the first row fixes which way X
// runs (CC increasing there), and every row is sorted by X that way. Positions are mirrored as
// needed so that x grows with col and y falls with row (the model's convention), scaled to
// metres, taken relative to the grid's centre (the gantry's origin is arbitrary; the ST
// rectangle is centred in front of the grid) and snapped to a rectilinear grid as for
// ingest_grid. The views are already rectified.
// Holes in the grid (every RR needs every CC; all of them listed in one error), two files for
// one view, or views of different sizes are lf::Errors naming the files; so are other image
// files in the folder (with allow_extra a warning naming them). Nothing is written then.
struct StanfordOptions {
  double metres_per_unit = 0.001;  // the archive's gantry positions are in millimetres
  double st_depth = 1.0;           // metres; the ST plane is z = -st_depth
  // Half width of the ST rectangle in metres; 0: st_depth / 2 (a 53 degree field of view).
  // The half height follows from the view aspect (square texels).
  double st_half_width = 0.0;
};
LightFieldInfo ingest_stanford(const std::filesystem::path& dir, const std::filesystem::path& out,
                               const StanfordOptions& stanford = {},
                               const IngestOptions& options = {});

// `lfedit ingest rig RIG.json IMAGES_DIR -o OUT.lf [--alpha DIR]`: raw camera images and the
// homographies that rectify them onto the ST plane (what calibration produces). RIG.json (JSON
// object; fields required unless marked optional; unknown fields are ignored):
//   {
//     "format": "lfedit-rig",                 // optional; when present, exactly this
//     "grid": {"rows": 3, "cols": 3},
//     "st": {"depth": 1.0, "half_width": 0.5, "half_height": 0.5},  // metres, centred on z
//     "view_size": {"width": 512, "height": 512},  // texels of the whole ST rectangle
//     "color_space": "srgb",                  // optional, of the images; default by extension
//     "alpha": "straight",                    // optional, how the images hold alpha; default:
//                                             //   the file's own convention (opaque if none)
//     "filter": "lanczos4",                   // optional: "lanczos4" (default) | "cubic"
//     "calibration_rms_px": 0.41,             // optional, copied to the provenance
//     "cameras": [                            // rows*cols entries, any order
//       {"name": "cam00",                     // optional; default: the image file name
//        "image": "cam00.png",                // relative to IMAGES_DIR
//        "row": 0, "col": 0,                  // grid place (row 0 the top row)
//        "position": [x, y],                  // camera on the UV plane z = 0, metres
//        "homography": [[h00, h01, h02], [h10, h11, h12], [h20, h21, h22]],
//        // optional, the lens and the calibration (what `lfedit calib` writes):
//        "intrinsics": {"fx": 812.4, "fy": 811.9, "cx": 639.2, "cy": 481.7},
//        "distortion": [k1, k2, p1, p2, k3],  // needs "intrinsics"
//        "center": [x, y, z],                 // informational: camera centre, rig frame, m
//        "rotation": [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]],  // informational
//        "rms_px": 0.31,                      // informational: its reprojection RMS, pixels
//        "lens": {"model": "k1k2p", "reason": "..."},  // informational: the distortion terms
//                                             //   calib fitted (k1, k1k2, k1k2p, full) and why
//        "sigma": {"fx": 0.4, "fy": 0.4, "cx": 0.3, "cy": 0.3, "center_m": 0.0008}
//       }, ...                                //   informational: one-sigma uncertainties
//     ]
//   }
// The homography maps a camera image point (x, y) to the ST texel point (s, t) (homogeneous,
// row-major 3x3): both in pixel units with (0, 0) at the top-left corner of the top-left pixel
// (pixel centres at +0.5), y down; (s, t) = (0, 0) is the ST rectangle's top-left corner and
// (width, height) of view_size its bottom-right, so ST coordinates a = s / width,
// b = 1 - t / height. Cameras sit on z = 0 as in ingest_grid (positions snapped to the grid).
//
// The lens fields are the model of lf/camera.hpp (OpenCV's pinhole and radial-tangential
// distortion). "intrinsics": focal lengths fx, fy > 0 and principal point cx, cy in pixels, in
// OpenCV's convention (pixel centres at integers, unlike the homography's). "distortion": OpenCV's
// five coefficients k1, k2, p1, p2, k3. A camera with a distortion (not all zero) has its
// homography act on UNDISTORTED camera points: the image the same intrinsics would have made
// through an ideal pinhole, in the corner convention above. "center" (3 numbers), "rotation" (3
// rows of 3 numbers, or 9 numbers, row-major: rig axes to camera axes, a rotation to 1e-4),
// "rms_px" (>= 0) and "sigma" (any of fx, fy, cx, cy in pixels, center_m in metres, each >= 0)
// are checked and reported but do not change the views. Every number must be finite.
//
// Each image is read to premultiplied linear RGBA (alpha from its own channel, or from the
// matte of the same file name in --alpha DIR) and warped by its homography with a Lanczos (or
// bicubic) filter, premultiplied so that soft alpha edges take no dark fringe. A camera with a
// distortion is undistorted in the same single resampling: each ST texel is traced through the
// inverse homography to its undistorted camera point, through the distortion to its point in
// the raw image, and the raw image is filtered once there (no intermediate undistorted image).
// Without a distortion the warp is exactly the plain homography warp. The views are
// then cropped to the common ST rectangle, the largest texel-aligned rectangle every camera
// covers, which becomes the light field's ST rectangle and view size. A camera covers a texel
// when the texel centre's point in the raw image lies inside the image's pixel-centre hull and,
// with a distortion, the lens model is invertible there (Newton's inverse from that raw point
// comes back to the texel's direction within 1e-3 px): past a fold of the distortion polynomial
// directions land back inside the image on pixels that belong to other directions, and those
// are not covered. A distortion that folds over inside the image where the view samples it (a
// texel the camera covers next to one whose raw point is inside the image but not invertible)
// is an lf::Error naming RIG.json, the camera and the field. A homography that is not finite,
// singular or ill-conditioned (condition number above 1e12 after scaling to unit norm), or
// that sends part of the ST rectangle to infinity (the homography's horizon crosses it) is an
// lf::Error naming RIG.json, the camera and the field; as are bad lens fields (a distortion
// without intrinsics, other than 5 numbers, fx or fy <= 0, a value that is not a finite
// number), missing images and cameras that share no region. Images in IMAGES_DIR that no
// camera names are a warning naming them (never an error: other shots often share the folder).
struct RigCameraReport {
  std::string name;
  double condition = 0.0;  // condition number of the (unit-norm) homography
  double coverage = 0.0;   // fraction of the whole ST rectangle the camera covers
  // How far (texels) the camera's covered region reaches past the common rectangle at its
  // nearest side: 0 for the cameras that bound it. A camera far from all others is misplaced
  // or mis-calibrated.
  int margin = 0;
  bool undistorted = false;      // the camera has a (non-zero) lens distortion, removed
  double distortion_px = 0.0;    // the largest shift the lens gives a point of the view (pixels)
  std::optional<double> rms_px;  // the camera's calibration RMS, when RIG.json gives it
  std::string lens;              // the distortion model calib fitted ("lens.model"), when given
};
struct RigReport {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;   // common rectangle in texels of the whole ST rectangle
  int full_width = 0, full_height = 0;  // view_size
  Rect st;                              // the common rectangle in the light field's frame
  std::vector<RigCameraReport> cameras;
  std::string summary() const;  // several lines for the command to print
};
LightFieldInfo ingest_rig(const std::filesystem::path& rig_json,
                          const std::filesystem::path& images_dir, const std::filesystem::path& out,
                          const IngestOptions& options = {}, RigReport* report = nullptr);

// A rig's rectification in memory, image by image (`lfedit matte --array RIG.json`): RIG.json
// read and checked as ingest_rig does (the same errors; the images' headers are read for their
// sizes), views row-major as in the light field ingest_rig makes.
class RigRectifier {
 public:
  RigRectifier(const std::filesystem::path& rig_json, const std::filesystem::path& images_dir);
  ~RigRectifier();
  RigRectifier(const RigRectifier&) = delete;
  RigRectifier& operator=(const RigRectifier&) = delete;

  const LightFieldInfo& info() const;  // grid, camera positions, the common ST rectangle, size
  const RigReport& report() const;
  const std::filesystem::path& image(int view) const;  // the image file of view `view`
  // `raw` (the camera's image, premultiplied linear, the size its file has) as view `view`: the
  // same warp as ingest_rig's. lf::Error for another size.
  Image rectify(int view, const Image& raw) const;
  // Where the raw image point `raw` (pixel corner convention: centres at +0.5) lands in the
  // view (texels, the same convention), or nothing outside the view or where the lens model has
  // no inverse.
  std::optional<Vec2> to_view(int view, const Vec2& raw) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lf
