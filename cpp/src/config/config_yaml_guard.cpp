// A guard in front of yaml-cpp for untrusted configuration text.
//
// yaml-cpp 0.7 never returns on some malformed input (a ',' at the top
// level of a document makes its parser emit null nodes until memory runs
// out). Every configuration text is therefore parsed twice: first into an
// event counter that gives up after a number of events no well-formed
// document of that length can produce, then into nodes. Deep nesting is
// bounded by yaml-cpp itself (YAML::DeepRecursion).
#include <yaml-cpp/eventhandler.h>

#include <sstream>

#include "config/config_fields.hpp"

namespace uavrelay::config_internal {
namespace {

// Counts parser events; throws a YAML::ParserException past `limit`.
class EventBudget : public YAML::EventHandler {
 public:
  explicit EventBudget(long limit) : limit_(limit) {}

  void OnDocumentStart(const YAML::Mark& mark) override { Tick(mark); }
  void OnDocumentEnd() override { Tick(mark_); }
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Tick(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Tick(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Tick(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Tick(mark);
  }
  void OnSequenceEnd() override { Tick(mark_); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Tick(mark);
  }
  void OnMapEnd() override { Tick(mark_); }

 private:
  void Tick(const YAML::Mark& mark) {
    mark_ = mark;
    if (++events_ > limit_) {
      throw YAML::ParserException(mark,
                                  "malformed document (the parser made no progress; "
                                  "a stray ',' outside [] or {}?)");
    }
  }

  long limit_;
  long events_ = 0;
  YAML::Mark mark_ = YAML::Mark::null_mark();
};

}  // namespace

std::vector<YAML::Node> LoadYamlDocuments(const std::string& text) {
  {
    std::istringstream in(text);
    YAML::Parser parser(in);
    // A character yields at most a few events (": " alone opens a null
    // key and a null value); 8 per byte is generous.
    EventBudget budget(8 * static_cast<long>(text.size()) + 1024);
    while (parser.HandleNextDocument(budget)) {
    }
  }
  return YAML::LoadAll(text);
}

YAML::Node LoadYamlValue(const std::string& text) {
  std::vector<YAML::Node> documents = LoadYamlDocuments(text);
  return documents.empty() ? YAML::Node() : documents.front();
}

}  // namespace uavrelay::config_internal
