// A learner's whole state carried into another through a checkpoint archive in memory (what a resume does).
#pragma once

#include <torch/torch.h>

#include <sstream>

namespace sratrl::testing {

template <typename Learner>
void CopyThroughCheckpoint(const Learner& from, Learner& to) {
  std::stringstream stream;
  {
    torch::serialize::OutputArchive out;
    from.Save(out);
    out.save_to(stream);
  }
  torch::serialize::InputArchive in;
  in.load_from(stream);
  to.Load(in);
}

}  // namespace sratrl::testing
