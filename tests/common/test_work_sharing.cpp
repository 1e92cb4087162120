// common::WorkSharing: parts of a loop run on the caller and on the threads serving, all of them
// once, and an exception of a part comes back to the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/work_sharing.hpp"

using wovenform::common::WorkSharing;

namespace {
/// One thread serving `ws` while the test runs.
struct Server {
  WorkSharing& ws;
  std::thread t;
  explicit Server(WorkSharing& w) : ws(w), t([this] { ws.serve(); }) {
    while (ws.serving() == 0) std::this_thread::yield();
  }
  ~Server() {
    ws.stop();
    t.join();
  }
};
void short_work() { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }
}  // namespace

TEST(WorkSharing, WithoutServersThePartsRunInOrderOnTheCaller) {
  const WorkSharing ws;
  std::vector<int> order;
  std::vector<std::thread::id> who;
  ws.parallel_for(5, [&](int c) {
    order.push_back(c);
    who.push_back(std::this_thread::get_id());
  });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  for (const auto& id : who) EXPECT_EQ(id, std::this_thread::get_id());
}

TEST(WorkSharing, EveryPartRunsOnceAndTheServerTakesSome) {
  WorkSharing ws;
  Server server(ws);
  std::vector<std::atomic<int>> runs(16);
  std::vector<std::thread::id> who(16);
  ws.parallel_for(16, [&](int c) {
    ++runs[c];
    who[c] = std::this_thread::get_id();
    short_work();
  });
  int on_server = 0;
  for (int c = 0; c < 16; ++c) {
    EXPECT_EQ(runs[c].load(), 1) << "part " << c;
    on_server += who[c] == server.t.get_id();
  }
  EXPECT_GT(on_server, 0);
  EXPECT_LT(on_server, 16);
  EXPECT_EQ(ws.parts_served(), on_server);
}

TEST(WorkSharing, TwoCallersAtOnceBothComplete) {
  WorkSharing ws;
  Server server(ws);
  std::atomic<int> a{0}, b{0};
  std::thread other([&] { ws.parallel_for(12, [&](int) { ++b, short_work(); }); });
  ws.parallel_for(12, [&](int) { ++a, short_work(); });
  other.join();
  EXPECT_EQ(a.load(), 12);
  EXPECT_EQ(b.load(), 12);
}

TEST(WorkSharing, TheLowestFailingPartIsRethrownAfterEveryPartRan) {
  WorkSharing ws;
  Server server(ws);
  std::atomic<int> ran{0};
  try {
    ws.parallel_for(8, [&](int c) {
      ++ran;
      short_work();
      if (c == 5 || c == 2) throw std::runtime_error("part " + std::to_string(c));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "part 2");
  }
  EXPECT_EQ(ran.load(), 8);
}
