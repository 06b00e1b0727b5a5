// `horizon inspect FOLDER`: registration and the parts shared by the session
// and maps summaries.

#include "inspect.hpp"

#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "horizon/pipeline/io/maps.hpp"
#include "horizon/pipeline/io/session.hpp"

namespace horizon::cli {
namespace inspect {

int report_problems(const std::filesystem::path& folder, const std::string& kind,
                    const std::vector<pipeline::FormatProblem>& problems, const Output& output) {
  if (output.as_json) {
    const nlohmann::json report{{"folder", folder.string()},
                                {"kind", kind},
                                {"sound", false},
                                {"problems", problems_json(problems)}};
    output.out << report.dump(2) << "\n";
    return kExitFailure;
  }
  output.out << folder.string() << ": not a sound " << kind << " folder (" << problems.size()
             << (problems.size() == 1 ? " problem" : " problems") << ")\n";
  for (const auto& problem : problems)
    output.out << "  " << problem.file << ": " << problem.message << "\n";
  return kExitFailure;
}

std::string fixed(double value, int decimals) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(decimals) << (value == 0 ? 0.0 : value);
  return text.str();
}

std::string matrix_text(const cv::Matx33d& matrix) {
  std::string text = "[";
  for (int row = 0; row < 3; ++row) {
    text += row ? ", [" : "[";
    for (int col = 0; col < 3; ++col)
      text += (col ? ", " : "") + nlohmann::json(matrix(row, col)).dump();
    text += "]";
  }
  return text + "]";
}

nlohmann::json problems_json(const std::vector<pipeline::FormatProblem>& problems) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& problem : problems) {
    const bool incomplete = problem.kind == pipeline::FormatProblem::Kind::Incomplete;
    list.push_back({{"file", problem.file},
                    {"message", problem.message},
                    {"kind", incomplete ? "incomplete" : "malformed"}});
  }
  return list;
}

void print_field(std::ostream& out, const std::string& label, const std::string& value) {
  out << std::left << std::setw(10) << label << value << "\n";
}

}  // namespace inspect

namespace {

int run_inspect(const std::filesystem::path& folder, bool as_json) {
  const inspect::Output output{std::cout, as_json};
  // A folder with only maps.json is a maps folder; anything else is read as a
  // session, so a wrong path is reported as a missing session.json.
  const bool maps = !std::filesystem::exists(folder / pipeline::kSessionManifestFile) &&
                    std::filesystem::exists(folder / pipeline::kMapsManifestFile);
  return maps ? inspect::inspect_maps(folder, output) : inspect::inspect_session(folder, output);
}

}  // namespace

void add_inspect_command(CLI::App& app, Action& run) {
  auto* command = app.add_subcommand(
      "inspect",
      "Check a session folder (or a maps folder) and summarise it: id, state, image size, lamps, "
      "camera and calibration; or list every problem found. Exit status 0 when the folder is "
      "sound and complete, 1 otherwise.");
  auto folder = std::make_shared<std::string>();
  auto as_json = std::make_shared<bool>(false);
  command->add_option("FOLDER", *folder, "session folder (with session.json) or maps folder")
      ->required();
  command->add_flag("--json", *as_json, "print a machine-readable summary instead");
  command->callback([&run, folder, as_json] {
    run = [folder, as_json] { return run_inspect(*folder, *as_json); };
  });
}

}  // namespace horizon::cli
