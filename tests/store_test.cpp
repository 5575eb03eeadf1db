// The in-memory trial store: ids, reservations and leases, outcomes told once, settings, and
// the exclusive section's all-or-nothing writes.
#include "smoothbeta/store.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <thread>

namespace smoothbeta {
namespace {

Reservation candidate(double a, double b, const std::string& where = {}) {
  Reservation r;
  r.x = Eigen::Vector2d(a, b);
  r.where = where;
  r.score = a + b;
  return r;
}

// What a test can see of a store, to check that a refused request changed nothing.
struct Snapshot {
  Index told;
  std::size_t pending;
  std::optional<std::string> setting;
  bool operator==(const Snapshot& o) const {
    return told == o.told && pending == o.pending && setting == o.setting;
  }
};
Snapshot snapshot(const TrialStore& s) {
  return {s.told_count(), s.pending(0.0).size(), s.setting("k")};
}

TEST(MemoryTrialStore, ReservationsGetNewIdsInOrderWithTheirLease) {
  MemoryTrialStore store(2);
  EXPECT_EQ(store.dims(), 2);
  const double before = store_clock_now();
  const auto r = store.reserve({candidate(1, 2, "a"), candidate(3, 4, "b")}, 60.0);
  const double after = store_clock_now();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NE(r[0].id, r[1].id);
  EXPECT_EQ(r[0].x, Eigen::Vector2d(1, 2));
  EXPECT_EQ(r[1].where, "b");
  EXPECT_EQ(r[1].score, 7.0);
  for (const Reservation& x : r) {
    EXPECT_GE(x.expires, before + 60.0);
    EXPECT_LE(x.expires, after + 60.0);
  }
  EXPECT_EQ(store.pending(before).size(), 2u);
  EXPECT_EQ(store.told_count(), 0);
}

TEST(MemoryTrialStore, IdsNeverRepeatAcrossReserveAppendAndThreads) {
  MemoryTrialStore store(2);
  std::set<TrialId> ids;
  for (const Reservation& r : store.reserve({candidate(0, 0), candidate(1, 1)}, 10.0))
    ids.insert(r.id);
  ids.insert(store.append(Trial{0, Eigen::Vector2d(5, 5), 1, 0, {}}));
  // A failed exclusive section does not give its ids out again.
  EXPECT_THROW(store.exclusive([&] {
                 ids.insert(store.reserve({candidate(2, 2)}, 10.0)[0].id);
                 throw std::runtime_error("body failed");
               }),
               std::runtime_error);
  ids.insert(store.reserve({candidate(3, 3)}, 10.0)[0].id);
  EXPECT_EQ(ids.size(), 5u);

  std::vector<std::vector<TrialId>> got(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < got.size(); ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) got[t].push_back(store.reserve({candidate(i, 0)}, 10.0)[0].id);
    });
  for (std::thread& t : threads) t.join();
  for (const auto& g : got) ids.insert(g.begin(), g.end());
  EXPECT_EQ(ids.size(), 5u + 800u);
}

TEST(MemoryTrialStore, RecordMovesAReservationToTheLogOnce) {
  MemoryTrialStore store(2);
  const auto r = store.reserve({candidate(1, 2, "here"), candidate(3, 4)}, 60.0);
  EXPECT_EQ(store.record(r[1].id, 0.0, 1.0), RecordStatus::kRecorded);
  EXPECT_EQ(store.record(r[0].id, 2.0, 3.0), RecordStatus::kRecorded);
  ASSERT_EQ(store.told_count(), 2);
  const std::vector<Trial> log = store.told();
  EXPECT_EQ(log[0].id, r[1].id);  // in the order told, not reserved
  EXPECT_EQ(log[0].x, Eigen::Vector2d(3, 4));
  EXPECT_EQ(log[0].failures, 1.0);
  EXPECT_EQ(log[1].where, "here");
  EXPECT_EQ(log[1].successes, 2.0);
  EXPECT_EQ(log[1].failures, 3.0);
  EXPECT_TRUE(store.pending(0.0).empty());
  ASSERT_EQ(store.told(1).size(), 1u);
  EXPECT_EQ(store.told(1)[0].id, r[0].id);
  EXPECT_TRUE(store.told(2).empty());

  // The same outcome again: a no-op.
  EXPECT_EQ(store.record(r[0].id, 2.0, 3.0), RecordStatus::kAlreadyRecorded);
  EXPECT_EQ(store.told_count(), 2);
}

TEST(MemoryTrialStore, ConflictingUnknownOrBadRequestsChangeNothing) {
  MemoryTrialStore store(2);
  store.set_setting("k", "v");
  const auto r = store.reserve({candidate(1, 2), candidate(3, 4)}, 60.0);
  store.record(r[0].id, 1.0, 0.0);
  const Snapshot before = snapshot(store);
  EXPECT_THROW(store.record(r[0].id, 0.0, 1.0), std::invalid_argument);  // another outcome
  EXPECT_THROW(store.record(r[1].id + 100, 1.0, 0.0), std::invalid_argument);  // never handed out
  EXPECT_THROW(store.record(r[1].id, 0.0, 0.0), std::invalid_argument);  // no count
  EXPECT_THROW(store.record(r[1].id, -1.0, 2.0), std::invalid_argument);
  EXPECT_THROW(store.record(r[1].id, NAN, 1.0), std::invalid_argument);
  EXPECT_THROW(store.append(Trial{0, Eigen::Vector3d(1, 2, 3), 1, 0, {}}), std::invalid_argument);
  EXPECT_THROW(store.append(Trial{0, Eigen::Vector2d(1, NAN), 1, 0, {}}), std::invalid_argument);
  EXPECT_THROW(store.append(Trial{0, Eigen::Vector2d(1, 2), 0, 0, {}}), std::invalid_argument);
  EXPECT_THROW(store.reserve({candidate(1, 2)}, 0.0), std::invalid_argument);
  Reservation wide;
  wide.x = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(store.reserve({candidate(1, 2), wide}, 10.0), std::invalid_argument);
  EXPECT_TRUE(snapshot(store) == before);
  EXPECT_EQ(store.told()[0].successes, 1.0);
}

TEST(MemoryTrialStore, AnExpiredReservationIsNoLongerPendingButStillRecorded) {
  MemoryTrialStore store(2);
  const auto r = store.reserve({candidate(1, 2), candidate(3, 4)}, 30.0);
  const double expires = r[0].expires;
  EXPECT_EQ(store.pending(expires - 1.0).size(), 2u);
  EXPECT_TRUE(store.pending(expires).empty());  // the lease runs up to, not including, expires
  EXPECT_TRUE(store.pending(expires + 1.0).empty());
  // A trial that really happened is kept, also after its lease.
  EXPECT_EQ(store.record(r[0].id, 0.0, 1.0), RecordStatus::kRecorded);
  EXPECT_EQ(store.told_count(), 1);
  EXPECT_EQ(store.pending(expires - 1.0).size(), 1u);
}

TEST(MemoryTrialStore, AppendedTrialsJoinTheLogInOrder) {
  MemoryTrialStore store(2);
  const auto r = store.reserve({candidate(9, 9)}, 60.0);
  const TrialId a = store.append(Trial{12345, Eigen::Vector2d(1, 1), 0.5, 0.5, "by hand"});
  EXPECT_NE(a, 12345);  // the store's id, not the caller's
  EXPECT_NE(a, r[0].id);
  store.record(r[0].id, 1.0, 0.0);
  const std::vector<Trial> log = store.told();
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].id, a);
  EXPECT_EQ(log[0].where, "by hand");
  EXPECT_EQ(log[0].successes, 0.5);
  EXPECT_EQ(log[1].id, r[0].id);
}

TEST(MemoryTrialStore, Settings) {
  MemoryTrialStore store(1);
  EXPECT_FALSE(store.setting("a").has_value());
  store.set_setting("a", "1");
  store.set_setting("b", "");
  store.set_setting("a", "2 3");
  EXPECT_EQ(store.setting("a"), std::optional<std::string>("2 3"));
  EXPECT_EQ(store.setting("b"), std::optional<std::string>(""));
}

TEST(MemoryTrialStore, ExclusiveUndoesWhatAFailedBodyWrote) {
  MemoryTrialStore store(2);
  store.set_setting("k", "before");
  const auto r = store.reserve({candidate(1, 2)}, 60.0);
  const Snapshot before = snapshot(store);
  EXPECT_THROW(store.exclusive([&] {
                 store.record(r[0].id, 1.0, 0.0);
                 store.append(Trial{0, Eigen::Vector2d(0, 0), 1, 0, {}});
                 store.reserve({candidate(5, 6)}, 60.0);
                 store.set_setting("k", "after");
                 EXPECT_EQ(store.told_count(), 2);  // visible inside the body
                 throw std::invalid_argument("no");
               }),
               std::invalid_argument);
  EXPECT_TRUE(snapshot(store) == before);
  // The undone reservation can still be told: it is open again.
  EXPECT_EQ(store.record(r[0].id, 1.0, 0.0), RecordStatus::kRecorded);

  // A body that succeeds keeps everything.
  store.exclusive([&] { store.set_setting("k", "kept"); });
  EXPECT_EQ(store.setting("k"), std::optional<std::string>("kept"));
}

TEST(MemoryTrialStore, ExclusiveIsOneStepForOtherThreads) {
  MemoryTrialStore store(1);
  // Each thread reads the counter setting and writes it plus one inside exclusive: without the
  // lock, increments would be lost.
  store.set_setting("n", "0");
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 250; ++i)
        store.exclusive([&] {
          const int n = std::stoi(*store.setting("n"));
          store.set_setting("n", std::to_string(n + 1));
        });
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(store.setting("n"), std::optional<std::string>("1000"));
}

TEST(MemoryTrialStore, ACopyIsASnapshot) {
  MemoryTrialStore store(2);
  const auto r = store.reserve({candidate(1, 2)}, 60.0);
  store.set_setting("k", "v");
  MemoryTrialStore copy(store);
  store.record(r[0].id, 1.0, 0.0);
  EXPECT_EQ(copy.told_count(), 0);
  EXPECT_EQ(copy.pending(0.0).size(), 1u);
  EXPECT_EQ(copy.record(r[0].id, 0.0, 1.0), RecordStatus::kRecorded);
  EXPECT_EQ(copy.setting("k"), std::optional<std::string>("v"));
  // Both go on numbering from where the copy was made, each on its own.
  EXPECT_EQ(copy.reserve({candidate(0, 0)}, 1.0)[0].id, store.reserve({candidate(0, 0)}, 1.0)[0].id);
  EXPECT_THROW(MemoryTrialStore(0), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta

// The checks every TrialStore passes (tests/store_contract.hpp), shared with the SQLite store.
#include "store_contract.hpp"
namespace smoothbeta {
struct MemoryFactory {
  std::shared_ptr<TrialStore> make(Index dims) { return std::make_shared<MemoryTrialStore>(dims); }
};
}  // namespace smoothbeta
// clang warns where the macro's optional last argument is left out, as GoogleTest shows it.
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wgnu-zero-variadic-macro-arguments"
#endif
INSTANTIATE_TYPED_TEST_SUITE_P(Memory, StoreContract, ::testing::Types<smoothbeta::MemoryFactory>);
