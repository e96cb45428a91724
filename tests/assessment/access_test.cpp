// Access rules live in the store (assessment/include/assess/store.h): every denied path is tried
// here and must be refused, leaving the data as it was; each allowed neighbour is tried too, so
// a rule that refuses everything fails.
#include <gmock/gmock.h>

#include "store_fixture.h"

using namespace assess;
using assesstest::kPw;
using assesstest::StoreTest;
using ::testing::HasSubstr;

namespace {

class AccessTest : public StoreTest {
 protected:
  void SetUp() override {
    StoreTest::SetUp();
    store_ = std::make_unique<Store>(OpenCohorts());
    tom_ = As(*store_, "tom");
    tia_ = As(*store_, "tia");
    bob_ = As(*store_, "bob");
    ina_ = As(*store_, "ina");
    ivo_ = As(*store_, "ivo");
    dora_ = As(*store_, "dora");
    tom_attempt_ = Attempt(*store_, tom_, 75);
    bob_attempt_ = Attempt(*store_, bob_, 55);
    tom_running_ = *store_->BeginAttempt(tom_, "pci.engage_lmca", 1, 0);
  }
  void ExpectDenied(const Status& st, const char* what) {
    ASSERT_FALSE(st.ok()) << what << " was allowed";
    EXPECT_THAT(st.error().message, HasSubstr("permission denied")) << what;
  }
  template <class T>
  void ExpectDenied(const Result<T>& r, const char* what) {
    ASSERT_FALSE(r.ok()) << what << " was allowed";
    EXPECT_THAT(r.error().message, HasSubstr("permission denied")) << what;
  }
  // what only an admin may do
  void ExpectNoUserManagement(const Actor& a) {
    ExpectDenied(store_->AddUser(a, "eve", Role::Admin, kPw), "AddUser");
    ExpectDenied(store_->AddUser(a, "eve", Role::Trainee, kPw), "AddUser trainee");
    ExpectDenied(store_->SetPassword(a, "root", "taken over!"), "SetPassword");
    ExpectDenied(store_->ListUsers(a), "ListUsers");
    ExpectDenied(store_->BulkAddAttempts(a, {}), "BulkAddAttempts");
    EXPECT_FALSE(store_->Login("eve", kPw, 0).ok());
    EXPECT_TRUE(store_->Login("root", kPw, 0).ok());
  }
  // what only an admin or director may do
  void ExpectNoCohortManagement(const Actor& a) {
    ExpectDenied(store_->AddCohort(a, "C"), "AddCohort");
    ExpectDenied(store_->AddToCohort(a, "A", "bob"), "AddToCohort");
    ExpectDenied(store_->AddExercise(a, ExerciseDesc{"pci.x", 1, "x", "PCI", 1, "s", 70, 90, 3, {}}), "AddExercise");
    ExpectDenied(store_->ReadAudit(a), "ReadAudit");
  }
  // another user's running attempt
  void ExpectNoWritingOthersAttempt(const Actor& a) {
    ExpectDenied(store_->JournalAttempt(a, tom_running_, Journal{5, "forged", {}}), "JournalAttempt");
    AttemptResult r;
    r.score = 100;
    r.pass = true;
    ExpectDenied(store_->FinishAttempt(a, tom_running_, r), "FinishAttempt");
    auto d = store_->GetAttempt(admin_, tom_running_);
    EXPECT_EQ(d->row.status, AttemptStatus::Running);
    EXPECT_EQ(d->record_bytes, 0);
  }
  std::unique_ptr<Store> store_;
  Actor tom_, tia_, bob_, ina_, ivo_, dora_;
  int64_t tom_attempt_ = 0, bob_attempt_ = 0, tom_running_ = 0;
};

}  // namespace

TEST_F(AccessTest, ATraineeReadsOnlyTheirOwnAttempts) {
  // allowed
  EXPECT_TRUE(store_->GetAttempt(tom_, tom_attempt_).ok());
  EXPECT_TRUE(store_->ReadRecord(tom_, tom_attempt_).ok());
  auto own = store_->ListAttempts(tom_, {});
  ASSERT_TRUE(own.ok());
  ASSERT_EQ(own->size(), 2u);  // the finished one and the running one
  for (const auto& r : *own) EXPECT_EQ(r.trainee, "tom");
  EXPECT_TRUE(store_->ListAttempts(tom_, AttemptFilter{"tom", "", "", 0, 0}).ok());
  // denied: another trainee's, in the same cohort or not
  ExpectDenied(store_->GetAttempt(tia_, tom_attempt_), "GetAttempt same cohort");
  ExpectDenied(store_->GetAttempt(tom_, bob_attempt_), "GetAttempt other cohort");
  ExpectDenied(store_->ReadRecord(tom_, bob_attempt_), "ReadRecord");
  ExpectDenied(store_->ListAttempts(tom_, AttemptFilter{"bob", "", "", 0, 0}), "ListAttempts bob");
  ExpectDenied(store_->ListAttempts(tia_, AttemptFilter{"tom", "", "", 0, 0}), "ListAttempts tom");
  ExpectDenied(store_->ListJigsawResults(tom_, "bob"), "ListJigsawResults");
  // a cohort filter shows nothing of others either
  auto cohort = store_->ListAttempts(tia_, AttemptFilter{"", "", "A", 0, 0});
  ASSERT_TRUE(cohort.ok());
  EXPECT_TRUE(cohort->empty());
}

TEST_F(AccessTest, ATraineeMayNotGiveFeedbackReportOrManage) {
  ExpectDenied(store_->AddFeedback(tom_, tom_attempt_, "I was great", 0), "AddFeedback own");
  ExpectDenied(store_->AddFeedback(tom_, bob_attempt_, "bad", 0), "AddFeedback other");
  ExpectDenied(store_->ReadCohort(tom_, "A", 0, 0, "csv report"), "ReadCohort own cohort");
  ExpectDenied(store_->ReadCohort(tom_, "B", 0, 0, "csv report"), "ReadCohort");
  ExpectNoUserManagement(tom_);
  ExpectNoCohortManagement(tom_);
  ExpectNoWritingOthersAttempt(tia_);
  // the cohorts a trainee sees are their own
  auto c = store_->ListCohorts(tom_);
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ((*c)[0].name, "A");
}

TEST_F(AccessTest, AnInstructorReadsOnlyTheirCohorts) {
  // allowed: their cohort's trainees
  EXPECT_TRUE(store_->GetAttempt(ina_, tom_attempt_).ok());
  EXPECT_TRUE(store_->ReadRecord(ina_, tom_attempt_).ok());
  EXPECT_TRUE(store_->AddFeedback(ina_, tom_attempt_, "fine", 0).ok());
  EXPECT_TRUE(store_->ReadCohort(ina_, "A", 0, 0, "pdf report").ok());
  auto list = store_->ListAttempts(ina_, {});
  ASSERT_TRUE(list.ok());
  for (const auto& r : *list) EXPECT_NE(r.trainee, "bob");
  EXPECT_EQ(list->size(), 2u);
  // denied: another cohort's trainee
  ExpectDenied(store_->GetAttempt(ina_, bob_attempt_), "GetAttempt");
  ExpectDenied(store_->ReadRecord(ina_, bob_attempt_), "ReadRecord");
  ExpectDenied(store_->AddFeedback(ina_, bob_attempt_, "meddling", 0), "AddFeedback");
  ExpectDenied(store_->ListAttempts(ina_, AttemptFilter{"bob", "", "", 0, 0}), "ListAttempts bob");
  ExpectDenied(store_->ListJigsawResults(ina_, "bob"), "ListJigsawResults");
  ExpectDenied(store_->ReadCohort(ina_, "B", 0, 0, "csv report"), "ReadCohort B");
  ExpectDenied(store_->GetAttempt(ivo_, tom_attempt_), "GetAttempt ivo");
  ExpectNoUserManagement(ina_);
  ExpectNoCohortManagement(ina_);
  ExpectNoWritingOthersAttempt(ina_);
  auto c = store_->ListCohorts(ina_);
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ((*c)[0].name, "A");
  EXPECT_EQ((*c)[0].instructors, std::vector<std::string>{"ina"});
  EXPECT_EQ((*c)[0].trainees, 2);
  // the feedback denied above was not stored
  EXPECT_TRUE(store_->GetAttempt(admin_, bob_attempt_)->feedback.empty());
}

TEST_F(AccessTest, ADirectorReadsEveryCohortButDoesNotManageUsers) {
  EXPECT_TRUE(store_->GetAttempt(dora_, bob_attempt_).ok());
  EXPECT_TRUE(store_->ReadCohort(dora_, "A", 0, 0, "csv").ok());
  EXPECT_TRUE(store_->ReadCohort(dora_, "B", 0, 0, "csv").ok());
  EXPECT_EQ(store_->ListCohorts(dora_)->size(), 2u);
  EXPECT_EQ(store_->ListAttempts(dora_, {})->size(), 3u);
  EXPECT_TRUE(store_->AddCohort(dora_, "C").ok());
  EXPECT_TRUE(store_->ReadAudit(dora_).ok());
  ExpectNoUserManagement(dora_);
  ExpectNoWritingOthersAttempt(dora_);
}

TEST_F(AccessTest, OnlyAnAdminManagesUsers) {
  EXPECT_TRUE(store_->AddUser(admin_, "eve", Role::Trainee, kPw).ok());
  EXPECT_TRUE(store_->SetPassword(admin_, "eve", "another password").ok());
  EXPECT_TRUE(store_->Login("eve", "another password", 0).ok());
  EXPECT_EQ(store_->ListUsers(admin_)->size(), 8u);
  ExpectNoWritingOthersAttempt(admin_);
}

TEST_F(AccessTest, AForgedOrForeignActorIsRefused) {
  // an Actor built by hand with the admin's id and role
  Actor forged{admin_.id, "root", Role::Admin, 42};
  ExpectDenied(store_->AddUser(forged, "eve", Role::Admin, kPw), "forged AddUser");
  ExpectDenied(store_->GetAttempt(forged, bob_attempt_), "forged GetAttempt");
  // a trainee's session with the role field edited
  Actor promoted = tom_;
  promoted.role = Role::Admin;
  ExpectDenied(store_->AddUser(promoted, "eve", Role::Admin, kPw), "promoted AddUser");
  ExpectDenied(store_->GetAttempt(promoted, bob_attempt_), "promoted GetAttempt");
  // a session another process's store issued
  auto other = Store::Open(path_);
  ASSERT_TRUE(other.ok());
  ExpectDenied(other->ListUsers(admin_), "foreign session");
  EXPECT_FALSE(store_->Login("eve", kPw, 0).ok());
}
