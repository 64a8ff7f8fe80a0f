// Every file of the fuzzers' seed corpora (tests/fuzz/corpus/), crashes the
// fuzzers once found included, replayed through the fuzz targets in the
// ordinary suite, so a regression shows up without clang or libFuzzer. The
// targets cover every reader of user files (datasets, scenarios, flag files,
// the detection cache, images, the importers' files), hence this suite's
// place beside the programs' (tests/fuzz counts as the apps layer).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#define LLVMFuzzerTestOneInput DatasetReaderFuzzOne
#include "tests/fuzz/dataset_reader_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput SolversFuzzOne
#include "tests/fuzz/solvers_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput ScenarioReaderFuzzOne
#include "tests/fuzz/scenario_reader_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput FlagFileFuzzOne
#include "tests/fuzz/flag_file_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput ImageHeaderFuzzOne
#include "tests/fuzz/image_header_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput ImporterFuzzOne
#include "tests/fuzz/importer_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput ApiArraysFuzzOne
#include "tests/fuzz/api_arrays_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput DetectionCacheFuzzOne
#include "tests/fuzz/detection_cache_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput BagReaderFuzzOne
#include "tests/fuzz/bag_reader_fuzzer.cc"
#undef LLVMFuzzerTestOneInput

namespace {

std::vector<std::vector<uint8_t>> Corpus(const std::string& name) {
  std::vector<std::vector<uint8_t>> out;
  const std::string dir = std::string(ACTIVECAL_SOURCE_DIR) + "/tests/fuzz/corpus/" + name;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return out;
}

using FuzzOne = int (*)(const uint8_t*, size_t);

void Replay(const std::string& name, FuzzOne target, size_t at_least) {
  const auto corpus = Corpus(name);
  EXPECT_GE(corpus.size(), at_least) << name;
  for (const auto& input : corpus) EXPECT_EQ(target(input.data(), input.size()), 0) << name;
}

TEST(FuzzCorpus, DatasetReaderReplaysEveryInput) { Replay("dataset_reader", DatasetReaderFuzzOne, 3); }
TEST(FuzzCorpus, SolversReplayEveryInputIncludingFoundCrashes) { Replay("solvers", SolversFuzzOne, 4); }
TEST(FuzzCorpus, ScenarioReaderReplaysEveryInput) { Replay("scenario_reader", ScenarioReaderFuzzOne, 2); }
TEST(FuzzCorpus, FlagFileReplaysEveryInput) { Replay("flag_file", FlagFileFuzzOne, 3); }
TEST(FuzzCorpus, ImageHeaderReplaysEveryInput) { Replay("image_header", ImageHeaderFuzzOne, 5); }
TEST(FuzzCorpus, ImporterReplaysEveryInput) { Replay("importer", ImporterFuzzOne, 4); }
TEST(FuzzCorpus, ApiArraysReplaysEveryInput) { Replay("api_arrays", ApiArraysFuzzOne, 4); }
TEST(FuzzCorpus, DetectionCacheReplaysEveryInput) { Replay("detection_cache", DetectionCacheFuzzOne, 1); }
TEST(FuzzCorpus, BagReaderReplaysEveryInput) { Replay("bag_reader", BagReaderFuzzOne, 3); }

}  // namespace
