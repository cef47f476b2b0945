#pragma once
// Sample files: JSON in the format of data/seed682.json (the reference sample).
//
//   "box": {"xlo", "xhi", "ylo", "yhi": numbers (m), "periodic_x", "periodic_y": booleans}
//   "particles": [[x, y, r], ...]   centres and radii (m)
//   "bonds": [[i, j], ...]          0-based particle indices
//   "bond_r0": [r0, ...]            stress-free centre distance of each bond (m)
//   "bond_yimage": [img_y, ...]     periodic image of j seen from i, in {-1, 0, 1}
//   "bond_ximage": [img_x, ...]     optional on reading (default all 0), always written
//   "fixed": [k, ...]               particles held at their reference position
//   "origin": "..."                 optional: how the sample was made (kept in Sample::origin)
//   "description", "units", "rho_particle", "rmin", "rmax", "bond_tolerance_gap_m",
//   "bond_rule", "fixed_rule", "stats", "provenance"
//                                   optional, accepted and ignored on reading (the seed's keys,
//                                   plus what a writer records)
// Any other top-level key, or any unknown key inside "box", is an error (a typo must not pass).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sample/sample.hpp"
#include "sample/sample_spec.hpp"

namespace ddem {

/// Reads a sample file. Every problem is collected and reported together as one InputError
/// with one line per problem, "FILE: /json/pointer = value: rule", e.g.
///   s.json: /bonds/12/1 = 990: particle index out of range [0, 682)
///   s.json: /particles/3/2 = -0.0001: radius must be > 0
/// (at most 100 lines, then one "... and N more problems" line). A JSON syntax error gives one
/// line "FILE: parse error at line L, column C: ...". Checked beyond the types: centres inside the
/// box (wrapped on periodic axes), bond indices in range and distinct, each pair once, images in
/// {-1, 0, 1} and 0 on walled axes, r0 > 0 and stress free (|r0 - |d|| <= kStressFreeRel r0),
/// fixed in range and unique, array lengths consistent.
/// The result satisfies check_sample: bonds normalised (normalise_bonds: a bond written [j, i]
/// is accepted and flipped), fixed sorted. origin is the file's "origin", else "file PATH".
/// fingerprint: when given, set to that of the bytes parsed (io/provenance.hpp).
Sample read_sample_json(const std::string& path, nlohmann::json* fingerprint = nullptr);

/// The same checks on a parsed document; `file` names it in the messages.
Sample sample_from_json(const nlohmann::json& doc, const std::string& file);

/// Writes s in the format above, always with bond_ximage, "origin" (s.origin), "units" and a
/// "stats" object from compute_stats. `extra` (an object, or null) is merged at the top level for
/// provenance; its keys must be among sample_json_extra_keys() (the reader accepts exactly those),
/// otherwise InputError. Numbers are written in the shortest form that reads back to the same
/// double, so write -> read is bit-exact. The file is written atomically: to a temporary file in
/// the same folder, then renamed over `path`. Throws InputError if s fails check_sample or the
/// file cannot be written.
void write_sample_json(const Sample& s, const std::string& path,
                       const nlohmann::json& extra = nlohmann::json::object());

/// The typed SampleSpec of the validated "sample" object `js` of the input file `file` (scene or
/// study; its schema's $defs/sample: file | hex | random, optional tile). A relative "file" path
/// is resolved against `base_dir` (the folder of the file that names it, never the working
/// folder); the sample file is read and checked here and its fingerprint (of the bytes parsed:
/// io/provenance.hpp) appended to `files`, a JSON array. A
/// sample file that cannot be read is a problem at /sample/file of `file`; the problems of its
/// text name the sample file.
SampleSpec read_sample_spec(const nlohmann::json& js, const std::string& file,
                            const std::string& base_dir, nlohmann::json& files);

/// make_sample(spec) with its problems placed under `pointer` in `file` (a file sample's own
/// problems already name the sample file).
Sample build_sample(const SampleSpec& spec, const std::string& file, const std::string& pointer,
                    const ProgressLine& progress = {});

/// Keys `extra` may carry: description, units, rho_particle, rmin, rmax, bond_tolerance_gap_m,
/// bond_rule, fixed_rule, provenance.
std::vector<std::string> sample_json_extra_keys();

}  // namespace ddem
