#pragma once
// Internal: the layers an operation on a stack runs on.

#include "turbo/error.h"
#include "turbo/stack.h"

#include <string>
#include <vector>

namespace turbo::detail {

// Per layer, 1 if the operation runs on it: the \p listed layers (each must exist and have its
// interior set), or every set layer if none is listed.
// \throw InvalidInputError naming the layer.
inline std::vector<char> chosen_layers(const LayerStack& st, const std::vector<int>& listed) {
    const int L = st.layer_count();
    std::vector<char> chosen(static_cast<std::size_t>(L), 0);
    if (listed.empty()) {
        for (int k = 0; k < L; ++k) chosen[static_cast<std::size_t>(k)] = st.layer(k).interior_set;
        return chosen;
    }
    for (int k : listed) {
        if (k < 0 || k >= L) throw InvalidInputError("layer " + std::to_string(k) + " does not exist");
        if (!st.layer(k).interior_set)
            throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset");
        chosen[static_cast<std::size_t>(k)] = 1;
    }
    return chosen;
}

}  // namespace turbo::detail
