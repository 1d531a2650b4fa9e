print "included ${n}"
