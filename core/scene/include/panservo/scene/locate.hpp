// Where panservo's files are, found from where the running code is (docs/install.md): an
// installed tree (<prefix>/bin/panservo, the Python package under <prefix>/lib/python3/...)
// or the build tree. Never the working folder. Environment variables are overrides only.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace panservo {

// The file of the program or shared object (the Python module) that holds this code.
std::filesystem::path self_path();

// The data folder: scenes/, sweeps/, baselines/ (and fonts/ when bundled). $PANSERVO_ASSETS_DIR
// when set, else <prefix>/share/panservo installed, else the source tree's assets/ for a
// program in the build tree; empty when there is none.
std::filesystem::path data_dir();

// A loadable module (e.g. "libpanservo_vision.so"): $<env> when set, else <prefix>/lib/panservo
// installed, else the build folder. The path it should be at even when it is missing, so that
// a message can name it.
std::filesystem::path module_path(const std::string& file, const char* env);

// The message of a module that did not load: who needs it, the file, why, and what provides it.
std::string module_error(const std::string& needer, const std::filesystem::path& path,
                         const std::string& why, const std::string& target,
                         const std::string& option);

// The scenes that come with panservo (<data>/scenes/*.toml), sorted.
std::vector<std::string> bundled_scenes();

}  // namespace panservo
