#pragma once
// HDF5 helpers shared by the frame writer and the checkpoint file (private to the library).
#include <hdf5.h>

namespace mlsph::io_detail {

/// Turns off HDF5's automatic error printing while alive (errors become exceptions instead).
class QuietHdf5Errors {
public:
    QuietHdf5Errors() {
        H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
    QuietHdf5Errors(const QuietHdf5Errors&) = delete;
    QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

private:
    H5E_auto2_t func_ = nullptr;
    void* data_ = nullptr;
};

} // namespace mlsph::io_detail
