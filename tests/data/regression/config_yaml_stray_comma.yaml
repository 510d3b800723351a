# Bad:"nnh_contrri_controller:
, 0
