// Layer report: see include/armrehab/report/.
namespace armrehab::report {}
