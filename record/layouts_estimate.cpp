// Field table of ipc/messages/estimate.hpp (message_layout.hpp says how it is checked against the struct).
#include "ipc/messages/estimate.hpp"
#include "record/layout_lists.hpp"
#include "record/message_layout.hpp"

namespace locomanip::record {
#define F LOCOMANIP_RECORD_FIELD

LOCOMANIP_RECORD_LAYOUT(ipc::BaseEstimate, F(header), F(status), F(contact_bits), F(position), F(quat),
                        F(rpy), F(linear_velocity), F(angular_velocity_world), F(angular_velocity_body),
                        F(foot_position), F(contact_trust), F(covariance_diagonal), F(resets),
                        F(rejected_measurements), F(update_count), F(sample_stamp_ns));

#undef F

std::vector<const MessageLayout*> EstimateMessageLayouts() {
  static constexpr MessageLayout kBaseEstimate = MakeMessageLayout<ipc::BaseEstimate>();
  return {&kBaseEstimate};
}

}  // namespace locomanip::record
