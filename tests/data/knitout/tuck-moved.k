;!knitout-2
;;Machine: SWGN2
;;Gauge: 15
;;Carriers: 1 2 3 4 5 6 7 8 9 10
;;Position: Center
; 10 needles of jersey, written for knitsim's tests and docs (public domain): f4 tucks in course 2
; and goes onto f5 with the loop of course 1 under it, on top of f5's loop; f7 tucks in course 4 and
; goes onto f6 first, below f6's loop; the emptied needles are knitted the next course (eyelets)
inhook 3
tuck - f10 3
tuck - f8 3
tuck - f6 3
tuck - f4 3
tuck - f2 3
tuck + f1 3
tuck + f3 3
tuck + f5 3
tuck + f7 3
tuck + f9 3
releasehook 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
tuck - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
xfer f4 b4
rack 1
xfer b4 f5
rack 0
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit - f10 3
knit - f9 3
knit - f8 3
tuck - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
xfer f6 b6
xfer f7 b7
rack -1
xfer b7 f6
rack 0
rack 0
xfer b6 f6
rack 0
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
knit - f10 3
knit - f9 3
knit - f8 3
knit - f7 3
knit - f6 3
knit - f5 3
knit - f4 3
knit - f3 3
knit - f2 3
knit - f1 3
knit + f1 3
knit + f2 3
knit + f3 3
knit + f4 3
knit + f5 3
knit + f6 3
knit + f7 3
knit + f8 3
knit + f9 3
knit + f10 3
xfer f10 b10
rack -1
xfer b10 f9
rack 0
knit - f9 3
xfer f9 b9
rack -1
xfer b9 f8
rack 0
knit - f8 3
xfer f8 b8
rack -1
xfer b8 f7
rack 0
knit - f7 3
xfer f7 b7
rack -1
xfer b7 f6
rack 0
knit - f6 3
xfer f6 b6
rack -1
xfer b6 f5
rack 0
knit - f5 3
xfer f5 b5
rack -1
xfer b5 f4
rack 0
knit - f4 3
xfer f4 b4
rack -1
xfer b4 f3
rack 0
knit - f3 3
xfer f3 b3
rack -1
xfer b3 f2
rack 0
knit - f2 3
xfer f2 b2
rack -1
xfer b2 f1
rack 0
knit - f1 3
outhook 3
drop f1
