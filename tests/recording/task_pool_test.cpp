#include "recording/task_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

namespace probeless {
namespace {

TEST(TaskPool, RunsEveryTaskAndCarriesItsException) {
  std::atomic<int> ran{0};
  std::vector<std::future<void>> done;
  {
    TaskPool pool(3);
    for (int i = 0; i < 50; ++i) done.push_back(pool.submit([&] { ++ran; }));
    done.push_back(pool.submit([] { throw std::runtime_error("cannot write image"); }));
    for (int i = 0; i < 50; ++i) done.push_back(pool.submit([&] { ++ran; }));
  }  // the destructor runs what is left, then joins
  EXPECT_EQ(ran.load(), 100);
  for (std::size_t i = 0; i < done.size(); ++i) {
    if (i == 50) {
      EXPECT_THROW(done[i].get(), std::runtime_error);
    } else {
      EXPECT_NO_THROW(done[i].get());
    }
  }
}

TEST(TaskPool, TasksRunAtTheSameTime) {
  TaskPool pool(2);
  std::promise<void> second_ran;
  std::future<void> second = second_ran.get_future();
  bool saw_second = false;
  // The first task waits for the second: on one thread it would wait in vain.
  auto a = pool.submit(
      [&] { saw_second = second.wait_for(std::chrono::seconds(5)) == std::future_status::ready; });
  auto b = pool.submit([&] { second_ran.set_value(); });
  a.get();
  b.get();
  EXPECT_TRUE(saw_second);
}

}  // namespace
}  // namespace probeless
