#pragma once
// Paths of the project's data files and of the shared folder beside the checkout.
#include <filesystem>
#include <string>

namespace imacatch::test {

inline std::filesystem::path source_dir() { return std::filesystem::path(IMACATCH_TEST_SOURCE_DIR); }
inline std::filesystem::path model_dir() { return source_dir() / "models"; }
inline std::filesystem::path config_dir() { return source_dir() / "configs"; }
// ../shared next to the project root (DESIGN.md); tests that need it GTEST_SKIP loudly if absent.
inline std::filesystem::path shared_dir() { return source_dir() / ".." / "shared"; }

}  // namespace imacatch::test
