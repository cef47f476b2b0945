// ddem table query TABLE.json --kt-over-kn 0.3 --porosity 0.1 [...] [--column NAME]: interpolated
// values of a study table (study/interpolate.hpp) with their error estimates.
// ddem table loo TABLE.json [--column NAME]: the table's leave-one-out errors, overall and along
// each axis, beside its realisation scatter: which axis to refine.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "io/study_json.hpp"

namespace ddem::cli {

namespace {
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
  const GridInterpolator grid(t);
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
  return kExitOk;
}

int table_query(const TableArgs& args) {
  const Table t = read_table(args.table);
  const GridInterpolator grid(t);
  std::vector<Problem> problems;
  std::vector<double> x(grid.axes().size(), NAN);
  for (const auto& [name, value] : args.at) {
    const int a = grid.axis(name);
    if (a >= 0) {
      x[static_cast<std::size_t>(a)] = value;
      continue;
    }
    bool fixed = false;
    for (const auto& [fname, fvalue] : grid.fixed())
      if (fname == name) {
        fixed = true;
        if (value != fvalue)
          problems.push_back(file_problem(args.table, name + " has the single value " + format_number(fvalue) + " in this table; asked for " + format_number(value)));
      }
    if (!fixed) problems.push_back(file_problem(args.table, name + " is not an axis of this table"));
  }
  for (std::size_t a = 0; a < x.size(); ++a)
    if (std::isnan(x[a]))
      problems.push_back(file_problem(args.table, std::string("give --") + grid.axes()[a].name + " (the table covers [" + format_number(grid.axes()[a].nodes.front()) + ", " + format_number(grid.axes()[a].nodes.back()) + "])"));
  throw_if_any(problems);
  const std::vector<int> columns = chosen_columns(t, args);
  std::printf("%-32s %14s %12s %-12s %12s %12s\n", "column", "value", "interp_err", "(along)", "sd", "se");
  for (const int c : columns) {
    Interpolated v;
    try {
      v = grid.at(c, x);
    } catch (const InputError& e) {
      throw e.in_file(args.table);
    }
    std::printf("%-32s %14.8g %12.3g %-12s %12.3g %12.3g\n", t.columns[static_cast<std::size_t>(c)].name.c_str(),
                v.value, v.loo_error, v.loo_axis.empty() ? "-" : v.loo_axis.c_str(), v.sd, v.se);
  }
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
    std::string flag = std::string("--") + axis;
    for (char& ch : flag)
      if (ch == '_') ch = '-';
    query->add_option_function<double>(
        flag, [&args, axis](double v) { args.at.emplace_back(axis, v); },
        std::string("Value of the axis ") + axis);
  }
  query->add_option("-c,--column", args.columns, "Columns to print (default: all)");
  CLI::App* loo = sub->add_subcommand(
      "loo", "Leave-one-out errors of a table, overall and along each axis, beside its scatter");
  loo->add_option("table", args.table, "table.json of a study folder")->required();
  loo->add_option("-c,--column", args.columns, "Columns to print (default: all)");
  loo->callback([&args] { args.loo = true; });
  sub->require_subcommand(1);
  return sub;
}

}  // namespace ddem::cli
