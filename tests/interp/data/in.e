# flow control
variable n index 7 8
variable a loop 3
label lp
print "a=$a n=$n"
if "$a == 2" then "print 'two'" elif "$a > 2" "print 'big $a'" else "print small"
next a
jump SELF lp
include inc.e
variable b equal 2.5e-3
variable c equal v_b*3+sqrt(2)
print "$(v_b*2) ${c} $(ln(10)) $(floor(2.7)) $(10%4) $(2>1)"
variable s string hello
print "${s} world"
variable s delete
variable x equal 1/3
print "third=${x}"
echo both
print 'quoted $n'
echo log
variable d loop 2 pad
print "d=$d"
