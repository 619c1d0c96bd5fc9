#include "commands.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "sawopt/error.hpp"
#include "sawopt/report.hpp"

namespace sawopt::cli {

CLI::Option* add_output_option(CLI::App& command, std::string& out) {
  return command.add_option("-o,--output", out, "write the JSON to OUT instead of stdout (\"-\": stdout)")
      ->option_text("OUT")
      ->check([](const std::string& path) {
        return path.empty() ? std::string("the output path is empty") : std::string();
      });
}

void emit_json(const nlohmann::json& doc, const std::string& out) {
  if (!out.empty() && out != "-") {
    write_json_file(out, doc);
    return;
  }
  const std::string text = dump_json(doc);
  // stdio rather than iostreams, so that a failed write (a full disk, a closed pipe) leaves
  // errno to say why.
  errno = 0;
  const bool written = std::fwrite(text.data(), 1, text.size(), stdout) == text.size();
  if (!written || std::fflush(stdout) != 0) {
    const int err = errno;
    throw InputError("<stdout>", "", std::string("cannot write: ") +
                                         (err != 0 ? std::strerror(err) : "write failed"));
  }
}

}  // namespace sawopt::cli
