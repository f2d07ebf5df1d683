// Test support: where the tests find the source tree, the shipped models, the shared data
// and the build's programs. The absolute paths live in one generated file
// (test_paths.cc.in, compiled into gausshand_test_paths), never in compile definitions, so
// that the other test sources compile identically in every clone and a compiler cache
// (ccache) shares them between clones.
#pragma once

#include <string>

namespace gausshand {
namespace testing_support {

std::string SourceDir();      // the repository's root
std::string ModelsDir();      // models/ in the source tree
std::string SharedDataDir();  // ../shared/data, or $GAUSSHAND_SHARED_DATA_DIR at configure time
std::string BinaryDir();      // the build tree's root (scratch files go below it)
std::string CliPath();        // the gausshand program; empty when the tools are not built

}  // namespace testing_support
}  // namespace gausshand
