;; What is really the case this morning: the pail was put back in the shed
;; last night, the hose hangs at the bench, neither heat lamp has a cover.
(define (problem water-the-seedlings)
  (:domain greenhouse)
  (:objects
    tin-pail - pail
    garden-hose - hose
    seedlings - plant
    lamp-1 lamp-2 - lamp)
  (:init
    (stored tin-pail)
    (at-hand garden-hose)
    (= (total-cost) 0))
  (:goal (watered seedlings))
  (:metric minimize (total-cost)))
