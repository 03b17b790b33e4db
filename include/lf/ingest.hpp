// Capture readers: turn a capture on disk into a NAME.lf/ light field.
#pragma once

#include <filesystem>
#include <string>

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

// Parses an HCI benchmark parameters.cfg; errors name the file, line and key.
HciParameters read_hci_parameters(const std::filesystem::path& cfg);

// The geometry of an HCI scene (DESIGN.md, data/README.md): camera (row, col) at
// x = (col - (nx-1)/2) * b, y = ((ny-1)/2 - row) * b, z = 0; the ST plane at z = -focus
// distance, half extents focus * sensor/2 / focal (sensor_size is the larger side), the same for
// every view. The UV rectangle is the cameras' bounding box grown by half a baseline.
LightFieldInfo hci_geometry(const HciParameters& p);

struct IngestOptions {
  bool quiet = false;  // no progress output
};

// `lfedit ingest hci DIR -o OUT.lf`: reads DIR/parameters.cfg and DIR/input_CamNNN.png
// (NNN = row * nx + col from the top left), checks every view (present, decodable, of the
// stated size), and writes OUT.lf atomically. Returns the written manifest.
LightFieldInfo ingest_hci(const std::filesystem::path& dir, const std::filesystem::path& out,
                          const IngestOptions& options = {});

}  // namespace lf
