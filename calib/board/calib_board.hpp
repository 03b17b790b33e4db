// Checkerboard detection and the calibration problem's initial guess (calib/board/): corners
// found by OpenCV, per-camera intrinsics from cv::calibrateCamera, per-shot board poses from
// cv::solvePnP, and every camera's pose in one frame by chaining through shared shots.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lf/calib.hpp"

namespace lf {

// The inner corners of `board` in an 8-bit grey image (row-major, width*height bytes), OpenCV
// pixel convention: cv::findChessboardCorners (global threshold), or cv::findChessboardCornersSB
// where it fails, then cv::cornerSubPix; nullopt when the whole board is not found. The order is
// made consistent between cameras: corner 0 is the one whose outer diagonal square is dark
// (boards with cols + rows odd have no 180-degree symmetry, so this fixes the order).
std::optional<std::vector<Vec2>> detect_board(const std::vector<uint8_t>& grey, int width,
                                              int height, const BoardSpec& board);

// Reads an image file as 8-bit grey (sRGB codes); lf::Error naming the file when unreadable.
std::vector<uint8_t> read_grey(const std::string& file, int* width, int* height);

struct BoardInitReport {
  std::vector<std::string> warnings;
};

// Fills problem.cameras[].initial and problem.initial_boards from the detections (cameras,
// shots, board and detections already set): per-camera intrinsics by cv::calibrateCamera (a
// focal guess of the image's larger side when a camera has fewer than 3 detections), board
// poses by cv::solvePnP, camera poses breadth-first over the camera-shot graph from
// `gauge_camera` (its frame is the solver frame). lf::Error names a camera without detections
// or one that shares no shot with the cameras reached from the gauge.
void initialise_problem(CalibProblem& problem, int gauge_camera, BoardInitReport* report);

// The camera folders of a shots folder DIR (not hidden ones), sorted: they fill the rows x cols
// grid row by row. lf::Error naming DIR when it is not a folder or the count does not match.
std::vector<std::filesystem::path> camera_folders(const std::filesystem::path& dir, int rows,
                                                  int cols);

// Reads a folder of checkerboard shots: DIR holds one folder per camera (sorted names fill the
// rows x cols grid row by row, row 0 the top), each one image per shot (.png, .jpg, .jpeg, .tif,
// .tiff, .bmp; the same file name in two folders is the same moment; a camera may lack a shot).
// Detects the board in every image in parallel (progress on a terminal unless quiet) and
// returns the problem with cameras, shots (those where some camera found the board), board and
// detections set; the initial guess is left to initialise_problem. lf::Error, naming the camera
// folder and file: a grid that does not match the folder count, an unreadable image, images of
// one camera that differ in size, a camera that never finds the board.
CalibProblem load_board_shots(const std::filesystem::path& dir, const BoardSpec& board, int rows,
                              int cols, bool quiet, std::vector<std::string>* warnings);

}  // namespace lf
