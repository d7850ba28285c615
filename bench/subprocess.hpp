// What the rows that run a Python script share: the script's command line, its run, and the
// files the bench and the script hand each other.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace clshade::bench {

// `s` as one shell word, for popen.
std::string shell_word(const std::string& s);

// Runs `command` through the shell; returns its stdout and exit status (-1: no normal exit).
std::pair<std::string, int> run_command(const std::string& command);

// Writes `bytes` bytes to `path`, or throws.
void write_file(const std::string& path, const void* data, std::size_t bytes);

// The last `max_chars` characters of a text file (an error log), trailing blanks dropped.
std::string tail_of_file(const std::string& path, std::size_t max_chars);

// Runs a script's `command` with its stderr sent to `err_path` and parses the last line it
// printed, the script's answer: anything a library prints before it is not. Throws, naming
// `script` and quoting the error log, when the script fails or prints no JSON.
nlohmann::json run_json_script(const std::string& command, const std::string& err_path,
                               const std::string& script);

// The numbers of the JSON array j[key].
std::vector<double> doubles(const nlohmann::json& j, const char* key);

}  // namespace clshade::bench
