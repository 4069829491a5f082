// Layer analysis: see include/armrehab/analysis/.
namespace armrehab::analysis {}
