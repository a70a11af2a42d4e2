#include "hddcal/io/csv_field.hpp"
#include "hddcal/output/export.hpp"

#include <fmt/format.h>

#include <cmath>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <set>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/version.hpp"
#include "io/json_eigen.hpp"

namespace hddcal {
namespace {

/// Longest text taken into a comment of the header (characters).
constexpr std::size_t kMaxCommentText = 200;

/// Text safe inside a C comment: printable ASCII and UTF-8 kept, control characters dropped,
/// "*/" and "/*" broken up, cut to kMaxCommentText.
std::string comment_text(const std::string& text, const char* fallback) {
  if (text.empty()) return fallback;
  std::string out;
  for (char c : text.substr(0, kMaxCommentText)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) continue;
    if ((c == '/' && !out.empty() && out.back() == '*') || (c == '*' && !out.empty() && out.back() == '/')) out += ' ';
    out += c;
  }
  return out.empty() ? fallback : out;
}

/// The upper-case C identifier of a triad; ArgumentError when the name cannot be one.
std::string identifier(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 32 && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                  std::all_of(name.begin(), name.end(),
                              [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
  if (!ok) throw ArgumentError(fmt::format("export: the triad name '{}' is not a C identifier", name.substr(0, 40)));
  std::string up = name;
  for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return up;
}

void check_finite(const TriadCalibration& t) {
  if (!t.correction_matrix().allFinite() || !t.offset.allFinite() || !t.angles_rad.allFinite())
    throw ArgumentError(fmt::format("export: triad {} has a value that is not finite", t.triad.name));
}

/// The thermal compensation's comment, where the calibration has a thermal record.
std::string thermal_comment(const Calibration& cal) {
  if (!cal.thermal) return "";
  return fmt::format(
      "/* Temperature (calibrate --thermal): a triad with HDDCAL_<T>_TH_OFFSET first brings a reading m at\n"
      " * temperature T (deg C) to HDDCAL_T_REF_C, with dT = T - HDDCAL_T_REF_C, per axis i:\n"
      " *   w_i = sum_{{n=1..3}} TH_OFFSET[i][n-1] * dT^n,  k_i = 1 + sum_{{n=1..3}} TH_SENSITIVITY[i][n-1] * dT^n,\n"
      " *   m_i <- OFFSET_i + (m_i - OFFSET_i - w_i) / k_i,\n"
      " * then corrects it as above. Calibrated over HDDCAL_T_MIN_C ... HDDCAL_T_MAX_C: flag a reading\n"
      " * outside that range (the polynomials extrapolate there). A coil's amplitude is divided by k_i. */\n"
      "#define HDDCAL_T_REF_C {:.17g}\n#define HDDCAL_T_MIN_C {:.17g}\n#define HDDCAL_T_MAX_C {:.17g}\n\n",
      cal.thermal->reference_c, cal.thermal->min_c, cal.thermal->max_c);
}

/// A triad's thermal coefficients as arrays (rows x, y, z; column n − 1 the coefficient of dTⁿ).
std::string thermal_arrays(const TriadCalibration& t, const std::string& name) {
  if (!t.thermal) return "";
  std::string out = fmt::format("/* {} thermal drift: offset degree {} ({}/degC^n), sensitivity degree {} (1/degC^n) */\n",
                                t.triad.name, t.thermal->offset_degree, t.triad.unit(), t.thermal->sensitivity_degree);
  for (const auto& [what, m] : {std::pair<const char*, const Eigen::Matrix3d*>{"OFFSET", &t.thermal->offset_coefficients},
                                {"SENSITIVITY", &t.thermal->sensitivity_coefficients}}) {
    out += fmt::format("static const double HDDCAL_{}_TH_{}[3][3] = {{\n", name, what);
    for (int r = 0; r < 3; ++r)
      out += fmt::format("  {{ {:.17g}, {:.17g}, {:.17g} }}{}\n", (*m)(r, 0), (*m)(r, 1), (*m)(r, 2), r < 2 ? "," : "");
    out += "};\n";
  }
  return out;
}

}  // namespace

void ExportIdentity::validate() const {
  // Characters, not bytes: a UTF-8 continuation byte does not start one.
  constexpr std::size_t kMaxIdentity = 64;
  for (const auto& [name, text] : {std::pair<const char*, const std::string*>{"unit identity", &unit}, {"date", &date}}) {
    const auto chars = std::count_if(text->begin(), text->end(),
                                     [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; });
    if (static_cast<std::size_t>(chars) > kMaxIdentity)
      throw ArgumentError(fmt::format("the {} must be at most {} characters, not '{}'", name, kMaxIdentity, excerpt(*text)));
  }
}

std::string export_c_header(const Calibration& cal, const ExportIdentity& id) {
  id.validate();
  std::set<std::string> names;
  for (const auto& t : cal.triads) {
    check_finite(t);
    if (!names.insert(identifier(t.triad.name)).second)
      throw ArgumentError(fmt::format("export: two triads are named {} in upper case", identifier(t.triad.name)));
  }
  std::string out = fmt::format(
      "/* hddcal correction, generated by hddcal {}.\n"
      " * unit: {}\n * date: {}\n * method: {}\n * source: {}\n"
      " * Correction of triad k: f_H = CT_k * (m_k - OFFSET_k), housing frame (x along the axis,\n"
      " * z down), m in mg (accelerometer) or nT (magnetometers). CT_k = C_k^T K_k^-1: the\n"
      " * misalignment C_k transposed, times the inverse scalar matrix K_k where estimated.\n"
      " * A triad with HDDCAL_<T>_NL (a non-linearity) linearises v = m - OFFSET first, x = v / NL_SCALE:\n"
      " *   u_i = v_i + NL_SCALE * sum_{{n=2..NL_DEGREE}} NL[i][n-2] * P_n(x_i)\n"
      " *             + NL_SCALE * NL_CROSS[i] * x_i * x_{{NL_PARTNER[i]}}   (cross-coupling; 0 without),\n"
      " *   P_2(x) = (3x^2 - 1)/2, P_3(x) = (5x^3 - 3x)/2, P_4(x) = (35x^4 - 30x^2 + 3)/8,\n"
      " * and then f_H = CT * u. */\n"
      "#ifndef HDDCAL_CORRECTION_H\n#define HDDCAL_CORRECTION_H\n\n",
      kVersion, comment_text(id.unit, "(unknown)"), comment_text(id.date, "(unknown)"), to_string(cal.method),
      comment_text(id.source, "(unknown)"));
  out += thermal_comment(cal);
  for (const auto& t : cal.triads) {
    const std::string name = identifier(t.triad.name);
    const Eigen::Matrix3d M = t.correction_matrix();
    const Eigen::Vector3d a = t.angles_rad * rad2deg(1.0);
    out += fmt::format("/* {} ({}): misalignment azimuth {:.4f}, pitch {:.4f}, roll {:.4f} deg", t.triad.name,
                       t.triad.unit(), a[0], a[1], a[2]);
    if (const auto s = t.sigma_rad()) {
      const Eigen::Vector3d sd = *s * rad2deg(1.0);
      out += fmt::format(" (1 sigma {:.4f}, {:.4f}, {:.4f})", sd[0], sd[1], sd[2]);
    }
    out += " */\n";
    out += fmt::format("static const double HDDCAL_{}_CT[3][3] = {{\n", name);
    for (int r = 0; r < 3; ++r)
      out += fmt::format("  {{ {:.17g}, {:.17g}, {:.17g} }}{}\n", M(r, 0), M(r, 1), M(r, 2), r < 2 ? "," : "");
    out += fmt::format("}};\nstatic const double HDDCAL_{}_OFFSET[3] = {{ {:.17g}, {:.17g}, {:.17g} }};\n", name,
                       t.offset[0], t.offset[1], t.offset[2]);
    if (const auto& nl = t.nonlinearity) {
      out += fmt::format("/* {} non-linearity: Legendre degrees 2 ... {} per axis (rows x, y, z), then the\n"
                         " * cross-coupling of each axis with its partner axis (0 = x, 1 = y, 2 = z) */\n",
                         t.triad.name, kMaxNonlinearDegree);
      out += fmt::format("#define HDDCAL_{}_NL_DEGREE {}\nstatic const double HDDCAL_{}_NL_SCALE = {:.17g};\n", name,
                         nl->shape.degree, name, nl->scale);
      out += fmt::format("static const double HDDCAL_{}_NL[3][{}] = {{\n", name, kNonlinearTermsPerAxis);
      for (int axis = 0; axis < 3; ++axis) {
        out += "  {";
        for (int n = 2; n <= kMaxNonlinearDegree; ++n)
          out += fmt::format(" {:.17g}{}", nl->coefficients[static_cast<std::size_t>(nonlinear_index(axis, n))],
                             n < kMaxNonlinearDegree ? "," : "");
        out += fmt::format(" }}{}\n", axis < 2 ? "," : "");
      }
      out += "};\n";
      const auto e = [&](int i) { return nl->coefficients[static_cast<std::size_t>(cross_index(i))]; };
      const int k = nl->shape.cross == 0 ? 1 : nl->shape.cross;  // partners of no use when NL_CROSS is 0
      out += fmt::format("static const double HDDCAL_{}_NL_CROSS[3] = {{ {:.17g}, {:.17g}, {:.17g} }};\n", name, e(0),
                         e(1), e(2));
      out += fmt::format("static const int HDDCAL_{}_NL_PARTNER[3] = {{ {}, {}, {} }};\n", name, cross_partner(0, k),
                         cross_partner(1, k), cross_partner(2, k));
    }
    out += thermal_arrays(t, name);
    out += "\n";
  }
  out += "#endif /* HDDCAL_CORRECTION_H */\n";
  return out;
}

std::string export_json_matrices(const Calibration& cal, const ExportIdentity& id) {
  id.validate();
  nlohmann::ordered_json j;
  j["format"] = "hddcal.correction.v1";
  j["unit"] = id.unit;
  j["date"] = id.date;
  j["method"] = to_string(cal.method);
  j["source"] = id.source;
  for (const auto& t : cal.triads) {
    check_finite(t);
    j["triads"][t.triad.name] = {{"CT", detail::to_json_array(t.correction_matrix())},
                                 {"offset", detail::to_json_array(t.offset)},
                                 {"unit", t.triad.unit()}};
    if (const auto& nl = t.nonlinearity) {
      auto& j_nl = j["triads"][t.triad.name]["nonlinearity"];
      j_nl = {{"model",
               "v = m - offset; x = v / scale; u_i = v_i + scale * sum_{n=2..degree} c[i][n-2] * P_n(x_i) + scale * "
               "cross[i] * x_i * x_partner[i]; f_H = CT u"},
              {"degree", nl->shape.degree},
              {"scale", nl->scale},
              {"coefficients", detail::to_json_array(nonlinear_table(nl->coefficients))}};
      if (nl->shape.cross != 0) {
        nlohmann::ordered_json cross = nlohmann::ordered_json::array(), partner = nlohmann::ordered_json::array();
        for (int i = 0; i < 3; ++i) {
          cross.push_back(nl->coefficients[static_cast<std::size_t>(cross_index(i))]);
          partner.push_back(cross_partner(i, nl->shape.cross));
        }
        j_nl["cross"] = cross;
        j_nl["partner"] = partner;
      }
    }
  }
  return j.dump(2) + "\n";
}

std::string export_owsg_model_info(const ErrorModel& model, const ExportIdentity& id) {
  id.validate();
  nlohmann::ordered_json j;
  j["Short Name"] = model.info.name;
  if (model.info.revision) {
    const double rev = *model.info.revision;  // 5 as 5, 5.1 as 5.1
    if (rev == std::floor(rev)) j["Revision No"] = static_cast<int>(rev);
    else j["Revision No"] = rev;
  }
  if (model.info.tortuosity_rad_per_m) j["Default Tortusity (rad/m)"] = *model.info.tortuosity_rad_per_m;
  j["Source"] = std::string("hddcal ") + kVersion;
  j["Unit"] = id.unit;
  j["Calibration Date"] = id.date;
  j["Calibration"] = id.source;
  return j.dump(1) + "\n";
}

}  // namespace hddcal
