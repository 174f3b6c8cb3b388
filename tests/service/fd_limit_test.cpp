#include "service/fd_limit.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

namespace probeless::service {
namespace {

TEST(FdLimit, ClientsGetWhatTheReserveLeaves) {
  EXPECT_EQ(clients_allowed_by(1024), 1024 - kReservedDescriptors);
  EXPECT_EQ(clients_allowed_by(kReservedDescriptors + 1), 1u);
  EXPECT_EQ(clients_allowed_by(kReservedDescriptors), 0u);
  EXPECT_EQ(clients_allowed_by(10), 0u);
  EXPECT_FALSE(clients_allowed_by(std::nullopt));
}

TEST(FdLimit, ReadsTheSoftLimit) {
  rlimit limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &limit), 0);
  const auto soft = descriptor_soft_limit();
  if (limit.rlim_cur == RLIM_INFINITY)
    EXPECT_FALSE(soft);
  else
    EXPECT_EQ(soft, static_cast<std::size_t>(limit.rlim_cur));
}

}  // namespace
}  // namespace probeless::service
