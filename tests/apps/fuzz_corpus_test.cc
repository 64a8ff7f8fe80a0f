// Every file of the fuzzers' seed corpora (tests/fuzz/corpus/), crashes the
// fuzzers once found included, replayed through the fuzz targets in the
// ordinary suite, so a regression shows up without clang or libFuzzer.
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

TEST(FuzzCorpus, DatasetReaderReplaysEveryInput) {
  const auto corpus = Corpus("dataset_reader");
  EXPECT_GE(corpus.size(), 3u);
  for (const auto& input : corpus) EXPECT_EQ(DatasetReaderFuzzOne(input.data(), input.size()), 0);
}

TEST(FuzzCorpus, SolversReplayEveryInputIncludingFoundCrashes) {
  const auto corpus = Corpus("solvers");
  EXPECT_GE(corpus.size(), 4u);
  for (const auto& input : corpus) EXPECT_EQ(SolversFuzzOne(input.data(), input.size()), 0);
}

}  // namespace
