// Checks of the whole command line made before any command starts its work:
// every argument is UTF-8 text, and no output names one of the inputs.
#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "adhuc/error.hpp"
#include "adhuc/files.hpp"
#include "commands.hpp"

namespace adhuc::cli {
namespace fs = std::filesystem;

namespace {

bool isUtf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80           ? 1
                    : (c >> 5) == 0x6  ? 2
                    : (c >> 4) == 0xE  ? 3
                    : (c >> 3) == 0x1E ? 4
                                       : 0;
    if (n == 0 || i + n > s.size()) return false;
    for (std::size_t k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return false;
    if (n == 2 && c < 0xC2) return false;  // overlong
    i += n;
  }
  return true;
}

std::string escaped(const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s)
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  return out;
}

// The options whose value is a file or folder the command writes.
const std::set<std::string>& outputOptions() {
  static const std::set<std::string> o{"--out",    "-o",      "--json",      "--video",
                                       "--draw",   "--chart", "--confusion", "--false-reports",
                                       "--births", "--stats", "--preview", "--bag"};
  return o;
}

// Options whose value is a picture, written in the format its name says.
const std::set<std::string>& pictureOptions() {
  static const std::set<std::string> o{"--chart", "--confusion", "--preview"};
  return o;
}

// A picture going to standard output, a FIFO, a device or a descriptor with
// no extension in its name is a PNG.
bool pngByDefault(const std::string& name) {
  if (name == "-") return true;
  if (fs::path(name).has_extension()) return false;
  try {
    return resolveOutput(name).kind != OutputKind::Replace;
  } catch (const Error&) {
    return false;
  }
}

// Whether `features` makes a feature cache (a folder) rather than one file.
bool makesFeatureCache(const std::string& command, const std::vector<std::string>& args) {
  return command == "features" && std::any_of(args.begin(), args.end(), [](const std::string& a) {
           return a == "--representation" || a == "--shard";
         });
}

// Outputs that are folders: "-" (standard output) means nothing for them.
bool isFolderOutput(const std::string& command, const std::string& option,
                    const std::vector<std::string>& args) {
  return option == "--draw" || (command == "sim" && option == "--out") ||
         option == "the output folder" ||
         (makesFeatureCache(command, args) && (option == "--out" || option == "-o"));
}

// p made absolute and normal, with symlinks resolved as far as it exists.
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal() : r;
}

bool inside(const fs::path& p, const fs::path& dir) {
  const auto rel = p.lexically_relative(dir);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

void checkArgumentsAreUtf8(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i)
    if (!isUtf8(args[i]))
      usageError("argument " + std::to_string(i + 1) + " ('" + escaped(args[i]) +
                 "') is not UTF-8: the engine writes the paths it is given into its JSON "
                 "outputs, which are UTF-8 text; give the file a UTF-8 name (or a link with one)");
}

// What each argument is: an output option's value, another option's value
// (an option followed by a word takes it), or positional ("-" is one).
struct ArgumentRoles {
  std::vector<std::pair<std::string, std::string>> outputs;  // (option, path)
  std::vector<std::string> optionValues, positional;
};

static ArgumentRoles argumentRoles(const std::vector<std::string>& args) {
  ArgumentRoles r;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (outputOptions().count(args[i]) && i + 1 < args.size()) {
      r.outputs.emplace_back(args[i], args[i + 1]);
      ++i;
    } else if (!args[i].starts_with("-") || args[i] == "-") {
      r.positional.push_back(args[i]);
    } else if (i + 1 < args.size() && !args[i + 1].starts_with("-")) {
      r.optionValues.push_back(args[++i]);
    }
  }
  return r;
}

// The label of the positional output (import's folder, convert's bag).
static std::string positionalOutputName(const std::string& command) {
  return command == "convert" ? "the output bag" : "the output folder";
}

bool checkOutputNames(const std::string& command, const std::vector<std::string>& args,
                      std::size_t positionalOutputs) {
  const ArgumentRoles roles = argumentRoles(args);
  auto outputs = roles.outputs;
  const auto& positional = roles.positional;
  if (positionalOutputs && !positional.empty() && (positional.back().empty() || positional.back() == "-"))
    outputs.emplace_back(positionalOutputName(command), positional.back());
  std::string toStdout;
  for (const auto& [what, out] : outputs) {
    if (out.empty()) usageError(command + ": " + what + " needs a name, got an empty one");
    if (out == "-" && isFolderOutput(command, what, args))
      usageError(command + ": " + what + " is a folder; '-' (standard output) cannot be one");
    if (out == "-" && !toStdout.empty())
      usageError(command + ": " + toStdout + " and " + what +
                 " both name '-': only one output can go to standard output");
    if (out == "-") toStdout = what;
    if (!isFolderOutput(command, what, args)) {
      try {
        resolveOutput(out);  // a folder, a block device, a socket: refused now, not after the work
      } catch (const InvalidArgument& e) {
        usageError(command + ": " + what + " " + e.what());
      }
    }
    if (pictureOptions().count(what) && !pngByDefault(out) && !cv::haveImageWriter(out))
      usageError(command + ": " + what + " '" + out + "': OpenCV cannot write a picture named '" +
                 fs::path(out).extension().string() +
                 "'; name a .png (or .jpg, .bmp, .tif) file, or '-' for a PNG on standard output");
  }
  // run, track and features write their results to standard output unless
  // given a file: another output cannot take it from them.
  const std::map<std::string, std::set<std::string>> results{
      {"run", {"--json"}}, {"track", {"--out", "-o"}}, {"features", {"--out", "-o"}}};
  if (const auto it = results.find(command);
      it != results.end() && !toStdout.empty() && !makesFeatureCache(command, args)) {
    bool given = false;
    for (const auto& [what, out] : outputs) given = given || it->second.count(what) > 0;
    if (!given)
      usageError(command + ": " + toStdout + " names '-', but " + command +
                 "'s results go to standard output: give them a file (" +
                 *it->second.begin() + " FILE), or the other output a file");
  }
  return !toStdout.empty();
}

void writePicture(const std::string& name, const cv::Mat& img) {
  const std::string ext = pngByDefault(name) ? ".png" : fs::path(name).extension().string();
  std::vector<unsigned char> bytes;
  if (!cv::imencode(ext, img, bytes)) throw Error(name + ": cannot encode the picture");
  writeFileAtomically(name, std::string(bytes.begin(), bytes.end()));
}

void refuseOutputsOverInputs(const std::string& command, const std::vector<std::string>& args,
                             std::size_t positionalOutputs) {
  ArgumentRoles roles = argumentRoles(args);
  auto& outputs = roles.outputs;  // (what, path)
  auto& positional = roles.positional;
  std::vector<std::string> inputs = roles.optionValues;  // an option's value: an input if it names a file
  // `import utd-mhad DEPTH OUT`, `convert SOURCE OUT`: the last positional arguments are outputs.
  for (std::size_t k = 0; k < positionalOutputs && !positional.empty(); ++k) {
    outputs.emplace_back(positionalOutputName(command), positional.back());
    positional.pop_back();
  }
  inputs.insert(inputs.end(), positional.begin(), positional.end());
  for (const auto& [what, out] : outputs) {
    if (out.empty() || out == "-") continue;
    const fs::path o = resolved(out);
    for (const auto& in : inputs) {
      std::error_code ec;
      if (in.empty() || !fs::exists(in, ec)) continue;  // sim:..., a number, a name
      const fs::path i = resolved(in);
      const bool same = fs::exists(out, ec) && fs::equivalent(out, in, ec);
      if (same || o == i)
        usageError(command + ": " + what + " '" + out + "' is the input '" + in +
                   "': refusing to overwrite it (name another file)");
      if (fs::is_directory(in, ec) && inside(o, i))
        usageError(command + ": " + what + " '" + out + "' lies inside the input '" + in +
                   "': refusing to write into it (name a file outside it)");
      if (fs::is_directory(out, ec) && inside(i, o) && what != "--draw")
        usageError(command + ": " + what + " '" + out + "' holds the input '" + in +
                   "': refusing to replace it (name another folder)");
    }
  }
}

}  // namespace adhuc::cli
