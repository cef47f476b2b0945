// ddem table query TABLE.json --kt-over-kn 0.3 --porosity 0.1 [...] [--column NAME]: interpolated
// values of a study table (study/interpolate.hpp) with their error estimates; --points FILE.csv
// (a header of axis names, a point per line) answers many points at once, as CSV.
// ddem table loo TABLE.json [--column NAME] [--worst N]: the table's leave-one-out errors, overall
// and along each axis, beside its realisation scatter: which axis to refine, and (--worst) at
// which nodes.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "io/json_file.hpp"
#include "io/study_json.hpp"

namespace ddem::cli {

namespace {

// The table's interpolator; its problems (not a grid, no rows, ...) are the table file's.
GridInterpolator interpolator(const Table& t, const std::string& file) {
  try {
    return GridInterpolator(t);
  } catch (const InputError& e) {
    throw e.in_file(file);
  }
}

// printf onto the end of `out`, however long the result (column names come from the table file).
template <class... Args>
void appendf(std::string& out, const char* format, Args... args) {
  const int n = std::snprintf(nullptr, 0, format, args...);
  if (n <= 0) return;
  const std::size_t at = out.size();
  out.resize(at + static_cast<std::size_t>(n) + 1);
  std::snprintf(&out[at], static_cast<std::size_t>(n) + 1, format, args...);
  out.resize(at + static_cast<std::size_t>(n));
}

// The command-line option of an axis: kt_over_kn -> --kt-over-kn.
std::string option(std::string axis) {
  for (char& ch : axis)
    if (ch == '_') ch = '-';
  return "--" + axis;
}

// The columns named by --column (all when none), or an error per unknown name.
std::vector<int> chosen_columns(const Table& t, const TableArgs& args) {
  std::vector<Problem> problems;
  std::vector<int> columns;
  for (const auto& name : args.columns) {
    const int c = t.column(name);
    if (c < 0) problems.push_back(file_problem(args.table, std::string("no column ") + name));
    columns.push_back(c);
  }
  throw_if_any(problems);
  if (columns.empty())
    for (std::size_t c = 0; c < t.columns.size(); ++c) columns.push_back(static_cast<int>(c));
  return columns;
}

int table_loo(const TableArgs& args) {
  const Table t = read_table(args.table);
  const GridInterpolator grid = interpolator(t, args.table);
  const std::vector<int> columns = chosen_columns(t, args);
  std::printf("# leave-one-out errors (absolute, and rms relative to the values), the median "
              "standard error of the mean (loo/se = rms_abs / median_se), and each node's error "
              "against its own realisation standard deviation: loo/sd their median, >sd the share of "
              "nodes above it (loo/sd above 1: interpolation, not the packings, limits the table "
              "along that axis; refine it)\n");
  std::printf("%-32s %-20s %6s %11s %11s %9s %11s %8s %8s %6s\n", "column", "along", "nodes",
              "max_abs", "rms_abs", "rms_rel", "median_se", "loo/se", "loo/sd", ">sd");
  for (const int c : columns) {
    const LooStats s = grid.leave_one_out(c);
    if (s.nodes == 0) continue;
    const char* name = t.columns[static_cast<std::size_t>(c)].name.c_str();
    auto line = [&](const char* along, const LooErrors& e) {
      std::printf("%-32s %-20s %6zu %11.3g %11.3g %9.3g %11.3g %8.3g %8.3g %6.2f\n", name, along,
                  e.nodes, e.max_abs, e.rms_abs, e.rms_rel, s.median_se, e.rms_abs / s.median_se,
                  e.median_over_sd, e.share_above_sd);
    };
    line("(all axes)", s);
    for (const auto& [axis, e] : s.by_axis) line(axis.c_str(), e);
  }
  if (args.worst == 0) return kExitOk;
  std::printf("\n# the nodes whose leave-one-out error stands highest above their own sd\n");
  std::printf("%-32s %-20s %11s %11s %8s  %s\n", "column", "along", "error", "sd", "error/sd", "node");
  for (const int c : columns)
    for (const GridInterpolator::LooNode& n : grid.worst_nodes(c, args.worst)) {
      std::string at;
      for (const auto& co : t.rows[n.row].coords)
        if (std::holds_alternative<double>(co.value))
          at += (at.empty() ? "" : " ") + co.axis + "=" + format_number(std::get<double>(co.value));
      std::printf("%-32s %-20s %11.3g %11.3g %8.3g  %s\n", t.columns[static_cast<std::size_t>(c)].name.c_str(),
                  n.axis.c_str(), n.error, n.sd, n.sd > 0 ? n.error / n.sd : NAN, at.c_str());
    }
  return kExitOk;
}

// The grid point of one query: a value per grid axis from `at` (axis name, value); a fixed axis
// may be given with its one value. Problems name `where`: the table (axis options) or a line of
// the points file (`in_file`), and a missing axis by its option or its column name.
std::vector<double> query_point(const GridInterpolator& grid, const std::string& where, bool in_file,
                                const std::vector<std::pair<std::string, double>>& at,
                                std::vector<Problem>& problems) {
  std::vector<double> x(grid.axes().size(), NAN);
  std::vector<char> given(x.size(), 0);  // a NaN value is given, not missing
  for (const auto& [name, value] : at) {
    const int a = grid.axis(name);
    if (std::isnan(value))
      problems.push_back(file_problem(where, (in_file ? name : option(name)) + " = nan: must be a number"));
    if (a >= 0) {
      x[static_cast<std::size_t>(a)] = value;
      given[static_cast<std::size_t>(a)] = 1;
      continue;
    }
    bool fixed = false;
    for (const auto& [fname, fvalue] : grid.fixed())
      if (fname == name) {
        fixed = true;
        if (value != fvalue && !std::isnan(value))
          problems.push_back(file_problem(where, name + " has the single value " + format_number(fvalue) + " in this table; asked for " + format_number(value)));
      }
    if (!fixed) problems.push_back(file_problem(where, name + " is not an axis of this table"));
  }
  bool complete = true;
  for (std::size_t a = 0; a < x.size(); ++a)
    if (std::isnan(x[a])) {
      complete = false;
      if (!given[a]) problems.push_back(file_problem(where, "give " + (in_file ? grid.axes()[a].name : option(grid.axes()[a].name)) + " (the table covers [" + format_number(grid.axes()[a].nodes.front()) + ", " + format_number(grid.axes()[a].nodes.back()) + "])"));
    }
  Problem outside;
  if (complete && !grid.inside(x, &outside)) problems.push_back(file_problem(where, outside.line()));
  return x;
}

// A query of a points file: its line number and its (axis, value) pairs.
struct PointLine {
  std::size_t line;
  std::vector<std::pair<std::string, double>> at;
};

// The queries of a points file: a header line of axis names, then one point per line, comma
// separated numbers (blank lines skipped). Lines with a problem are left out (and reported).
std::vector<PointLine> read_points(const std::string& path, std::vector<Problem>& problems) {
  std::istringstream in(read_input_text(path, "a CSV file of points"));
  auto split = [](const std::string& line) {
    std::vector<std::string> out(1);
    for (const char ch : line) {
      if (ch == ',') out.emplace_back();
      else if (ch != ' ' && ch != '\r') out.back() += ch;
    }
    return out;
  };
  std::string line;
  if (!std::getline(in, line)) throw InputError(file_problem(path, "is empty: a header line of axis names is expected"));
  const std::vector<std::string> header = split(line);
  std::vector<PointLine> points;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \r") == std::string::npos) continue;
    const std::vector<std::string> cells = split(line);
    const std::string where = path + ":" + std::to_string(n);
    if (cells.size() != header.size()) {
      problems.push_back(file_problem(where, std::to_string(cells.size()) + " values for the header's " + std::to_string(header.size()) + " axes"));
      continue;
    }
    PointLine point{n, {}};
    bool ok = true;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      std::size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(cells[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cells[k].size() || !std::isfinite(v)) {
        problems.push_back(file_problem(where, header[k] + " = '" + cells[k] + "' is not a finite number"));
        ok = false;
      }
      point.at.emplace_back(header[k], v);
    }
    if (ok) points.push_back(std::move(point));
  }
  if (points.empty() && problems.empty()) problems.push_back(file_problem(path, "has no point below its header"));
  return points;
}

int table_query(const TableArgs& args) {
  const Table t = read_table(args.table);
  const GridInterpolator grid = interpolator(t, args.table);
  std::vector<Problem> problems;
  if (!args.points.empty() && !args.at.empty())
    problems.push_back(file_problem(args.points, "give the points either in this file or as axis options, not both"));
  std::vector<std::pair<std::string, std::vector<double>>> queries;  // where, grid point
  if (args.points.empty()) {
    queries.emplace_back(args.table, query_point(grid, args.table, false, args.at, problems));
  } else if (problems.empty()) {
    for (const PointLine& p : read_points(args.points, problems)) {
      const std::string where = args.points + ":" + std::to_string(p.line);
      queries.emplace_back(where, query_point(grid, where, true, p.at, problems));
    }
  }
  throw_if_any(problems);
  const std::vector<int> columns = chosen_columns(t, args);
  // Every answer before any is printed (a failed node a point needs is reported alone). One
  // answer: a table for the eye; several (--points): CSV, the point's axes first.
  const bool csv = !args.points.empty();
  std::string out;
  if (csv) {
    for (const GridAxis& a : grid.axes()) out += a.name + ",";
    out += "column,value,interp_err,along,sd,se\n";
  } else {
    appendf(out, "%-32s %14s %12s %-12s %12s %12s\n", "column", "value", "interp_err", "(along)", "sd", "se");
  }
  for (const auto& [where, x] : queries)
    for (const int c : columns) {
      Interpolated v;
      try {
        v = grid.at(c, x);
      } catch (const InputError& e) {
        if (!csv) throw e.in_file(args.table);
        throw InputError(file_problem(where, e.problems().front().line() + " (in " + args.table + ")"));
      }
      const char* name = t.columns[static_cast<std::size_t>(c)].name.c_str();
      const char* along = v.loo_axis.empty() ? "-" : v.loo_axis.c_str();
      if (csv) {
        for (const double xa : x) out += format_number(xa) + ",";
        appendf(out, "%s,%.17g,%.17g,%s,%.17g,%.17g\n", name, v.value, v.loo_error, along, v.sd, v.se);
      } else {
        appendf(out, "%-32s %14.8g %12.3g %-12s %12.3g %12.3g\n", name, v.value, v.loo_error, along, v.sd, v.se);
      }
    }
  std::fputs(out.c_str(), stdout);
  return kExitOk;
}

}  // namespace

int table(const TableArgs& args) { return args.loo ? table_loo(args) : table_query(args); }

CLI::App* add_table(CLI::App& app, TableArgs& args) {
  CLI::App* sub = app.add_subcommand("table", "Query a study table");
  CLI::App* query = sub->add_subcommand(
      "query", "Interpolated values with error estimates: ddem table query TABLE.json --kt-over-kn 0.3 ...");
  query->add_option("table", args.table, "table.json of a study folder")->required();
  for (const char* axis : {"kt_over_kn", "kn_over_ep", "nu_p", "porosity", "n_particles",
                           "refinement", "safety", "wavelength_over_diameter"}) {
    query->add_option_function<double>(
        option(axis), [&args, axis](double v) { args.at.emplace_back(axis, v); },
        std::string("Value of the axis ") + axis);
  }
  query->add_option("--points", args.points,
                    "CSV of query points (a header line of axis names, one point per line): "
                    "answers them all, as CSV on stdout");
  query->add_option("-c,--column", args.columns, "Columns to print (default: all)");
  CLI::App* loo = sub->add_subcommand(
      "loo", "Leave-one-out errors of a table, overall and along each axis, beside its scatter");
  loo->add_option("table", args.table, "table.json of a study folder")->required();
  loo->add_option("-c,--column", args.columns, "Columns to print (default: all)");
  loo->add_option("--worst", args.worst,
                  "Also list, per column, the N nodes whose error stands highest above their own "
                  "sd: where to refine")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  loo->callback([&args] { args.loo = true; });
  sub->require_subcommand(1);
  return sub;
}

}  // namespace ddem::cli
