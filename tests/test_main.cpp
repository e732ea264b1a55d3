// doctest's main, which also tells CTest when a suite could run nothing here (tests/skip.h).
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdio>
#include <mutex>
#include <set>
#include <string>

#include "skip.h"

namespace {

std::mutex g_mutex;
std::set<std::string> g_skipped;  // test cases that called mark_skipped
std::string g_current;
int g_started = 0;

// Counts the test cases that run and remembers which one is running.
class CaseCounter : public doctest::IReporter {
public:
  explicit CaseCounter(const doctest::ContextOptions&) {}
  void report_query(const doctest::QueryData&) override {}
  void test_run_start() override {}
  void test_run_end(const doctest::TestRunStats&) override {}
  void test_case_start(const doctest::TestCaseData& data) override {
    std::lock_guard lock(g_mutex);
    g_current = data.m_name;
    ++g_started;
  }
  void test_case_reenter(const doctest::TestCaseData&) override {}
  void test_case_end(const doctest::CurrentTestCaseStats&) override {}
  void test_case_exception(const doctest::TestCaseException&) override {}
  void subcase_start(const doctest::SubcaseSignature&) override {}
  void subcase_end() override {}
  void log_assert(const doctest::AssertData&) override {}
  void log_message(const doctest::MessageData&) override {}
  void test_case_skipped(const doctest::TestCaseData&) override {}
};

}  // namespace

REGISTER_LISTENER("cubist_case_counter", 1, CaseCounter);

namespace cubist::testing {
void mark_skipped() {
  std::lock_guard lock(g_mutex);
  g_skipped.insert(g_current);
}
}  // namespace cubist::testing

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  const int result = context.run();
  if (context.shouldExit() || result != 0) return result;
  if (g_started > 0 && static_cast<int>(g_skipped.size()) == g_started) {
    std::printf("SKIPPED: every test case here skipped (%d)\n", g_started);
    return cubist::testing::kSkippedExitCode;
  }
  return 0;
}
