;; What the human believes: the pail is still next to the robot, where the
;; human left it yesterday. The hose and the lamps are as they really are.
(define (problem water-the-seedlings)
  (:domain greenhouse)
  (:objects
    tin-pail - pail
    garden-hose - hose
    seedlings - plant
    lamp-1 lamp-2 - lamp)
  (:init
    (at-hand tin-pail)
    (at-hand garden-hose)
    (= (total-cost) 0))
  (:goal (watered seedlings))
  (:metric minimize (total-cost)))
