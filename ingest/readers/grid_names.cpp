#include "grid_names.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <utility>

#include "lf/error.hpp"

namespace lf::detail {

namespace fs = std::filesystem;

namespace {

std::string cell(long long row, long long col) {
  return "row " + std::to_string(row) + ", col " + std::to_string(col);
}

}  // namespace

NamePattern compile_name_pattern(const std::string& p, const std::string& where) {
  NamePattern g;
  std::string out;
  int groups = 0, depth = 0;
  bool in_class = false;
  auto fail = [&](const std::string& what) {
    throw Error(where + ": " + what + " in \"" + p + "\"");
  };
  for (size_t i = 0; i < p.size(); ++i) {
    const char c = p[i];
    if (c == '\\') {
      if (i + 1 >= p.size()) fail("a '\\' escapes nothing at the end");
      out += c;
      out += p[++i];
      continue;
    }
    if (in_class) {
      if (c == ']') in_class = false;
      out += c;
      continue;
    }
    if (c == '[') {
      in_class = true;
      out += c;
      continue;
    }
    if (c == ')') {
      if (depth == 0)
        fail("unbalanced parentheses: a ')' at " + std::to_string(i) + " closes nothing");
      --depth;
      out += c;
      continue;
    }
    if (c != '(') {
      out += c;
      continue;
    }
    ++depth;
    if (i + 1 < p.size() && p[i + 1] == '?') {
      size_t j = i + 2;
      if (j < p.size() && p[j] == 'P') ++j;
      if (j + 1 < p.size() && p[j] == '<' && p[j + 1] != '=' && p[j + 1] != '!') {
        const size_t close = p.find('>', j);
        if (close == std::string::npos) fail("a group name (?<... has no '>'");
        const std::string name = p.substr(j + 1, close - j - 1);
        int* slot = name == "row"   ? &g.row
                    : name == "col" ? &g.col
                    : name == "x"   ? &g.x
                    : name == "y"   ? &g.y
                                    : nullptr;
        if (!slot) fail("unknown group name (?<" + name + ">...) (known: row, col, x, y)");
        if (*slot) fail("the group (?<" + name + ">...) appears twice");
        *slot = ++groups;
        out += '(';
        i = close;
        continue;
      }
      out += c;  // (?:...), (?=...), (?!...): not capturing
      continue;
    }
    ++groups;
    out += c;
  }
  if (in_class) fail("a '[' is not closed");
  if (depth != 0) fail("unbalanced parentheses: " + std::to_string(depth) + " '(' not closed");
  if (!g.row || !g.col) fail("the groups (?<row>...) and (?<col>...) are both needed");
  if (bool(g.x) != bool(g.y)) fail("the groups (?<x>...) and (?<y>...) come together");
  try {
    // libstdc++'s polynomial mode (its breadth-first executor): the default depth-first one
    // backtracks exponentially on nested repetitions such as ((a*)*)* (a 40-byte pattern took
    // minutes on a folder of short names) and recurses once per character. Polynomial mode
    // refuses back-references (error_complexity, reported below).
    g.regex = std::regex(out, std::regex::ECMAScript | std::regex_constants::__polynomial);
  } catch (const std::regex_error& e) {
    fail(std::string("not a regular expression std::regex accepts (") + e.what() + ")");
  }
  if (g.regex.mark_count() != unsigned(groups)) fail("could not number the groups");
  return g;
}

bool is_image_file(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* e :
       {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", ".bmp", ".tga", ".webp"}) {
    if (ext == e) return true;
  }
  return false;
}

std::string list_file_names(const std::vector<fs::path>& files, size_t max) {
  std::string out;
  for (size_t i = 0; i < files.size() && i < max; ++i)
    out += (i ? ", " : "") + files[i].filename().string();
  if (files.size() > max) out += " and " + std::to_string(files.size() - max) + " more";
  return out;
}

FolderCheck check_folders(const std::vector<fs::path>& named) {
  FolderCheck check;
  std::set<fs::path> names, folders;
  std::error_code ec;
  for (const fs::path& f : named) {
    const fs::path n = f.lexically_normal();
    names.insert(n);
    folders.insert(n.parent_path());
    if (!fs::is_regular_file(f, ec)) check.missing.push_back(f);
  }
  for (const fs::path& folder : folders) {
    const fs::path dir = folder.empty() ? fs::path(".") : folder;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> here;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (!e.is_regular_file(ec) || !is_image_file(e.path())) continue;
      const fs::path p = (folder / e.path().filename()).lexically_normal();
      if (!names.count(p)) here.push_back(p);
    }
    std::sort(here.begin(), here.end());
    check.extra.insert(check.extra.end(), here.begin(), here.end());
  }
  return check;
}

namespace {

// The views sorted by one coordinate and cut at the blocks-1 widest gaps into the cameras of
// each column (by x) or row (by y, falling): each view's block, and the block means. A block of
// another size than views/blocks, or a view more than a quarter of the mean block spacing off
// its block's mean, is an error naming the files.
std::vector<int> blocks_by(const std::vector<NamedView>& views, int blocks, bool by_x,
                           const std::string& where, std::vector<double>* means) {
  const size_t n = views.size(), per = n / size_t(blocks);
  auto coord = [&](size_t i) { return by_x ? views[i].x : views[i].y; };
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  // Columns left to right (x growing), rows top to bottom (y falling).
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return by_x ? coord(a) < coord(b) : coord(a) > coord(b);
  });
  std::vector<size_t> gaps(n > 0 ? n - 1 : 0);
  std::iota(gaps.begin(), gaps.end(), size_t(0));
  auto gap = [&](size_t k) { return std::abs(coord(order[k + 1]) - coord(order[k])); };
  std::stable_sort(gaps.begin(), gaps.end(), [&](size_t a, size_t b) { return gap(a) > gap(b); });
  std::vector<size_t> cuts(gaps.begin(), gaps.begin() + (blocks - 1));
  std::sort(cuts.begin(), cuts.end());
  std::vector<int> block(n, 0);
  std::vector<std::vector<size_t>> members(static_cast<size_t>(blocks));
  size_t b = 0;
  for (size_t k = 0; k < n; ++k) {
    block[order[k]] = int(b);
    members[b].push_back(order[k]);
    if (b < cuts.size() && cuts[b] == k) ++b;
  }
  const char* line = by_x ? "column" : "row";
  const std::string grid_of = std::to_string(blocks) + (by_x ? " columns" : " rows") + " of " +
                              std::to_string(per) + " cameras";
  std::string wrong;
  for (size_t k = 0; k < members.size(); ++k) {
    if (members[k].size() == per) continue;
    std::vector<fs::path> files;
    for (size_t i : members[k]) files.push_back(views[i].file);
    wrong += std::string(wrong.empty() ? "" : "; ") + line + " " + std::to_string(k) + " (" +
             (by_x ? "x" : "y") + " from " + number_text(coord(members[k].front())) + " to " +
             number_text(coord(members[k].back())) + " m) holds " + std::to_string(files.size()) +
             ": " + list_file_names(files);
  }
  if (!wrong.empty()) {
    throw Error(where + ": the positions in the names do not form a grid of " + grid_of + ": " +
                wrong);
  }
  means->assign(size_t(blocks), 0.0);
  for (size_t i = 0; i < n; ++i) (*means)[size_t(block[i])] += coord(i) / double(per);
  if (blocks < 2) return block;
  const double step = std::abs(means->back() - means->front()) / double(blocks - 1);
  for (size_t i = 0; i < n; ++i) {
    const double mean = (*means)[size_t(block[i])];
    if (!(step > 0.0) || std::abs(coord(i) - mean) > 0.25 * step) {
      throw Error(where + ": the positions in the names do not form a grid of " + grid_of + ": " +
                  views[i].file.filename().string() + " at " + (by_x ? "x" : "y") + " = " +
                  number_text(coord(i)) + " m is more than a quarter cell (" +
                  number_text(0.25 * step) + " m) from its " + line + "'s " + (by_x ? "x" : "y") +
                  " = " + number_text(mean) + " m");
    }
  }
  return block;
}

}  // namespace

NamedGrid place_named_views(const std::vector<NamedView>& views, int rows, int cols,
                            const std::string& where) {
  if (views.empty()) throw Error(where + ": no file in the folder matches");
  std::set<long long> row_set, col_set;
  for (const NamedView& v : views) {
    row_set.insert(v.row);
    col_set.insert(v.col);
  }
  const std::vector<long long> row_ids(row_set.begin(), row_set.end());
  const std::vector<long long> col_ids(col_set.begin(), col_set.end());
  auto numbers = [](const std::vector<long long>& ids) {
    std::string s;
    for (size_t i = 0; i < ids.size() && i < 12; ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
    return s + (ids.size() > 12 ? ", ..." : "");
  };
  if (rows > 0 && size_t(rows) != row_ids.size()) {
    throw Error(where + ": grid.rows is " + std::to_string(rows) + " but the names give " +
                std::to_string(row_ids.size()) + " row numbers (" + numbers(row_ids) + ")");
  }
  if (cols > 0 && size_t(cols) != col_ids.size()) {
    throw Error(where + ": grid.cols is " + std::to_string(cols) + " but the names give " +
                std::to_string(col_ids.size()) + " col numbers (" + numbers(col_ids) + ")");
  }
  NamedGrid grid;
  grid.rows = int(row_ids.size());
  grid.cols = int(col_ids.size());
  if (int64_t(grid.rows) * grid.cols > 1 << 20)
    throw Error(where + ": the names give more than 2^20 views");
  const size_t n = size_t(grid.rows) * size_t(grid.cols);
  auto rank = [](const std::vector<long long>& ids, long long v) {
    return int(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
  };
  // By the numbers: rank of the row number, rank of the col number.
  std::vector<int> at(n, -1), num_row(views.size()), num_col(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    num_row[i] = rank(row_ids, views[i].row);
    num_col[i] = rank(col_ids, views[i].col);
    int& slot = at[size_t(num_row[i]) * grid.cols + num_col[i]];
    if (slot >= 0) {
      throw Error(where + ": " + views[size_t(slot)].file.filename().string() + " and " +
                  views[i].file.filename().string() + " are both " +
                  cell(views[i].row, views[i].col));
    }
    slot = int(i);
  }
  std::vector<std::string> holes;
  for (size_t k = 0; k < n; ++k) {
    if (at[k] < 0) holes.push_back(cell(row_ids[k / grid.cols], col_ids[k % grid.cols]));
  }
  if (!holes.empty()) {
    std::string list;
    for (size_t i = 0; i < holes.size() && i < 20; ++i) list += (i ? "; " : "") + holes[i];
    if (holes.size() > 20) list += "; and " + std::to_string(holes.size() - 20) + " more";
    throw Error(where + ": " + std::to_string(holes.size()) + " of the " + std::to_string(n) +
                " views of the " + std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
                " grid the names give have no file: " + list + " (as the names number them)");
  }
  const bool positioned = views.front().has_position;
  if (!positioned) {
    for (size_t k = 0; k < n; ++k) grid.files.push_back(views[size_t(at[k])].file);
    return grid;
  }

  // By position: columns by x, rows by y (descending), whatever the numbers say.
  std::vector<double> col_x, row_y;
  const std::vector<int> pos_col = blocks_by(views, grid.cols, true, where, &col_x);
  const std::vector<int> pos_row = blocks_by(views, grid.rows, false, where, &row_y);
  std::vector<int> placed(n, -1);
  for (size_t i = 0; i < views.size(); ++i) {
    int& slot = placed[size_t(pos_row[i]) * grid.cols + pos_col[i]];
    if (slot >= 0) {
      throw Error(where + ": the positions in the names do not form a grid: " +
                  views[size_t(slot)].file.filename().string() + " and " +
                  views[i].file.filename().string() + " both fall at row " +
                  std::to_string(pos_row[i]) + ", col " + std::to_string(pos_col[i]) + " of the " +
                  std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
                  " grid by position");
    }
    slot = int(i);
  }
  for (size_t k = 0; k < n; ++k) {
    const NamedView& v = views[size_t(placed[k])];
    grid.files.push_back(v.file);
    grid.positions.push_back({v.x, v.y});
  }
  // How the placement differs from the numbers, said, never done silently.
  bool col_same = true, col_reversed = true, row_same = true, row_reversed = true;
  for (size_t i = 0; i < views.size(); ++i) {
    col_same = col_same && pos_col[i] == num_col[i];
    col_reversed = col_reversed && pos_col[i] == grid.cols - 1 - num_col[i];
    row_same = row_same && pos_row[i] == num_row[i];
    row_reversed = row_reversed && pos_row[i] == grid.rows - 1 - num_row[i];
  }
  if (col_same && row_same) return grid;
  grid.reordered = true;
  if ((col_same || col_reversed) && (row_same || row_reversed)) {
    if (!col_same)
      grid.notes.push_back(where +
                           ": the col numbers in the names grow to the left (x falls with col "
                           "number): the columns are placed by x, col 0 the leftmost camera");
    if (!row_same)
      grid.notes.push_back(where +
                           ": the row numbers in the names grow upward (y grows with row "
                           "number): the rows are placed by y, row 0 the top camera");
    return grid;
  }
  size_t moved = 0, first = views.size();
  for (size_t i = 0; i < views.size(); ++i) {
    if (pos_col[i] != num_col[i] || pos_row[i] != num_row[i]) {
      ++moved;
      if (first == views.size()) first = i;
    }
  }
  const NamedView& f = views[first];
  grid.notes.push_back(where + ": " + std::to_string(moved) + " of the " +
                       std::to_string(views.size()) +
                       " views are placed by their positions elsewhere than their row/col "
                       "numbers say (e.g. " +
                       f.file.filename().string() + ": " + cell(f.row, f.col) +
                       " by its numbers, row " + std::to_string(pos_row[first]) + ", col " +
                       std::to_string(pos_col[first]) + " of the grid by position)");
  return grid;
}

}  // namespace lf::detail
