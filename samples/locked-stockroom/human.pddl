;; The human's picture lacks two atoms of the robot's initial state, the way
;; the paper's benchmark problems were made: the keycard (so, in the human's
;; model, the door can never be opened -- no plan) and the lights.
(define (problem bring-the-toner)
  (:domain stockroom)
  (:objects
    stock-door - door
    toner - item)
  (:init
    (locked stock-door)
    (behind toner stock-door))
  (:goal (delivered toner)))
